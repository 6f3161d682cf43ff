// The extension module sinterdem._core: the library's case reader and writer, the check, the run
// of a case (driver/run.hpp) and the stepped simulation (driver/stepper.hpp). The Python package
// (python/sinterdem/) wraps it; docs/python.md describes what users see.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/case_check.hpp"
#include "sinterdem/driver/run.hpp"
#include "sinterdem/driver/stepper.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/io/case_writer.hpp"

namespace py = pybind11;

namespace {

using sdem::Case;
using sdem::Stepper;
using sdem::Vec3;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "a Vec3 array is an n x 3 array of doubles");

// Raises the exception class NAME of sinterdem._errors with MESSAGE.
void raise_python(const char* name, const std::string& message) {
    const py::object cls = py::module_::import("sinterdem._errors").attr(name);
    PyErr_SetObject(cls.ptr(), py::str(message).ptr());
}

// The exceptions of the library as the package's: bad input as InputError (a ValueError), a
// run-time failure as RunError, a signal during the specimen generation as KeyboardInterrupt.
void translate_exceptions(std::exception_ptr p) {
    try {
        if (p) std::rethrow_exception(p);
    } catch (const sdem::InputError& e) {
        raise_python("InputError", e.what());
    } catch (const sdem::RuntimeFailure& e) {
        raise_python("RunError", e.what());
    } catch (const sdem::Interrupted& e) {
        PyErr_SetString(e.signal() == SIGTERM ? PyExc_SystemExit : PyExc_KeyboardInterrupt, e.what());
    }
}

// After a signal stopped the work: KeyboardInterrupt for SIGINT, SystemExit(143) for SIGTERM,
// as the command exits 130 / 143.
[[noreturn]] void raise_interrupt(int signal, const std::string& message) {
    if (signal == SIGTERM)
        PyErr_SetObject(PyExc_SystemExit, py::int_(sdem::interrupt_exit_code(signal)).ptr());
    else
        PyErr_SetString(PyExc_KeyboardInterrupt, message.c_str());
    throw py::error_already_set();
}

Case load_case(const std::string& path, const std::vector<std::string>& overrides) {
    return sdem::read_case(path, overrides);
}

py::dict check_dict(const Case& c) {
    const sdem::CaseCheck r = sdem::check_case(c);
    py::dict d;
    d["resolved_toml"] = r.resolved_toml;
    d["time_step"] = r.time_step ? py::object(py::float_(*r.time_step)) : py::object(py::none());
    d["warnings"] = r.warnings;
    d["materials"] = r.materials;
    d["particles"] = r.particles;
    d["walls"] = r.walls;
    d["stages"] = r.stages;
    return d;
}

// The run of `sinterdem run`: returns its exit code (0), raises on a failure or a signal. The
// handlers of SIGINT and SIGTERM are the runner's while it runs (core/interrupt.hpp), Python's
// again afterwards; the interpreter runs other threads meanwhile.
int run(const Case& c, const std::string& out_dir, std::optional<int> threads, bool quiet, bool force,
        bool resume) {
    sdem::RunOptions o;
    o.out_dir = out_dir;
    o.threads = threads;
    o.quiet = quiet;
    o.force = force;
    o.resume = resume;
    int code = 0;
    {
        const py::gil_scoped_release unlocked;
        code = sdem::run_case(c, o);
    }
    if (code == sdem::kExitSigint || code == sdem::kExitSigterm)
        raise_interrupt(code == sdem::kExitSigint ? SIGINT : SIGTERM,
                        "interrupted by " +
                            std::string(sdem::interrupt_name(code == sdem::kExitSigint ? SIGINT : SIGTERM)) +
                            "; the outputs so far and the checkpoint are in " + out_dir +
                            ": continue with resume=True");
    return code;
}

// A read-only NumPy view of N rows of COLUMNS values of type T at DATA (row stride STRIDE bytes),
// which keeps OWNER alive.
template <class T>
py::array view(const T* data, std::size_t n, std::size_t columns, std::size_t stride,
               const py::object& owner) {
    static T empty{};
    if (n == 0) data = &empty;  // NumPy wants a pointer even for no elements
    std::vector<py::ssize_t> shape{py::ssize_t(n)}, strides{py::ssize_t(stride)};
    if (columns > 1) {
        shape.push_back(py::ssize_t(columns));
        strides.push_back(py::ssize_t(sizeof(T)));
    }
    py::array a(py::dtype::of<T>(), shape, strides, data, owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

py::array vec3_view(const std::vector<Vec3>& v, const py::object& owner) {
    return view(v.empty() ? nullptr : &v[0].x, v.size(), 3, sizeof(Vec3), owner);
}
template <class T>
py::array scalar_view(const std::vector<T>& v, const py::object& owner) {
    return view(v.data(), v.size(), 1, sizeof(T), owner);
}

// Steps the stepper with the interpreter unlocked and the runner's signal handling; raises
// KeyboardInterrupt when a signal stopped it.
template <class F>
void stepping(F&& f) {
    int signal = 0;
    {
        const py::gil_scoped_release unlocked;
        const sdem::InterruptScope interrupts;
        f();
        signal = sdem::pending_interrupt();
    }
    if (signal != 0)
        raise_interrupt(signal, "interrupted by " + std::string(sdem::interrupt_name(signal)) +
                                    " (the simulation stopped after a whole step and can go on)");
}

// The touching pairs and bonded contacts (copies: a neighbour rebuild resizes the pair arrays).
py::dict contacts(const Stepper& s) {
    const sdem::Simulation& sim = s.simulation();
    const auto& p = sim.particles();
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    std::vector<std::size_t> k_of;
    for (std::size_t k = 0; k < pl.size(); ++k)
        if (pc.touching[k] || pc.state[k] != sdem::kFrictional) k_of.push_back(k);
    const py::ssize_t m = py::ssize_t(k_of.size());
    py::array_t<std::int64_t> i({m}), j({m}), id_i({m}), id_j({m});
    py::array_t<std::uint8_t> regime({m}), touching({m});
    py::array_t<double> neck({m}), force({m, py::ssize_t(3)}), elastic({m}), sintering({m});
    auto ri = i.mutable_unchecked<1>(), rj = j.mutable_unchecked<1>(), rii = id_i.mutable_unchecked<1>(),
         rjj = id_j.mutable_unchecked<1>();
    auto rr = regime.mutable_unchecked<1>(), rt = touching.mutable_unchecked<1>();
    auto rn = neck.mutable_unchecked<1>(), re = elastic.mutable_unchecked<1>(),
         rs = sintering.mutable_unchecked<1>();
    auto rf = force.mutable_unchecked<2>();
    for (py::ssize_t q = 0; q < m; ++q) {
        const std::size_t k = k_of[std::size_t(q)], a = pl.owner[k], b = pl.partner[k];
        ri(q) = std::int64_t(a);
        rj(q) = std::int64_t(b);
        rii(q) = p.id[a];
        rjj(q) = p.id[b];
        rr(q) = pc.state[k];
        rt(q) = pc.touching[k];
        rn(q) = pc.neck_radius[k] * (p.radius[a] + p.radius[b]);
        for (int d = 0; d < 3; ++d) rf(q, d) = pc.force[k][d];
        re(q) = pc.normal_elastic[k];
        rs(q) = pc.normal_sintering[k];
    }
    py::dict d;
    d["i"] = i;
    d["j"] = j;
    d["id_i"] = id_i;
    d["id_j"] = id_j;
    d["regime"] = regime;
    d["touching"] = touching;
    d["neck_radius"] = neck;
    d["force"] = force;
    d["normal_elastic"] = elastic;
    d["normal_sintering"] = sintering;
    return d;
}

// Each particle's average stress (paper Eq. 13-16, symmetrized as in particles.csv), n x 3 x 3: a
// copy, computed from the contact forces of the last step.
py::array_t<double> particle_stress(const Stepper& s) {
    const std::vector<sdem::Mat3> stress = sdem::particle_stresses(s.simulation());
    const py::ssize_t n = py::ssize_t(stress.size());
    py::array_t<double> a({n, py::ssize_t(3), py::ssize_t(3)});
    auto r = a.mutable_unchecked<3>();
    for (py::ssize_t i = 0; i < n; ++i) {
        const sdem::Mat3 m = stress[std::size_t(i)].symmetric();
        for (int u = 0; u < 3; ++u)
            for (int v = 0; v < 3; ++v) r(i, u, v) = m.m[u][v];
    }
    return a;
}

// The name of each material index of Particles::material (None for one no particle has).
py::list material_names(const Stepper& s) {
    const sdem::Simulation& sim = s.simulation();
    const auto& p = sim.particles();
    std::vector<std::optional<std::string>> names;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const std::size_t slot = std::size_t(p.material[i]);
        if (slot >= names.size()) names.resize(slot + 1);
        if (!names[slot]) names[slot] = sim.materials()[std::size_t(sim.case_material(i))].name;
    }
    py::list out;
    for (const auto& n : names) out.append(n ? py::object(py::str(*n)) : py::object(py::none()));
    return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "sinterdem's C++ library (use the package sinterdem, docs/python.md)";
    m.attr("version") = SINTERDEM_VERSION;
    py::register_exception_translator(translate_exceptions);

    py::class_<Case>(m, "CaseData")
        .def_readonly("path", &Case::path)
        .def_readonly("overrides", &Case::overrides)
        .def("to_toml", [](const Case& c) { return sdem::case_to_toml(c); })
        .def("check", &check_dict)
        .def_property_readonly("stage_names", [](const Case& c) {
            std::vector<std::string> names;
            for (const auto& s : c.stages) names.push_back(s.name);
            return names;
        });
    m.def("load_case", &load_case, py::arg("path"), py::arg("overrides"));
    m.def("run", &run, py::arg("case"), py::arg("out_dir"), py::arg("threads"), py::arg("quiet"),
          py::arg("force"), py::arg("resume"));

    py::class_<Stepper>(m, "Stepper")
        .def(py::init([](const Case& c, bool verbose) {
                 const py::gil_scoped_release unlocked;
                 const sdem::InterruptScope interrupts;  // the generation polls it
                 return new Stepper(c, verbose);
             }),
             py::arg("case"), py::arg("verbose"))
        .def("step",
             [](Stepper& s, std::uint64_t n) {
                 std::uint64_t taken = 0;
                 stepping([&] { taken = s.step(n); });
                 return taken;
             })
        .def("run_to_end_of", [](Stepper& s, std::size_t k) { stepping([&] { s.run_to_end_of(k); }); })
        .def("set_on_stage_end",
             [](Stepper& s, std::optional<py::function> f) {
                 if (!f) {
                     s.on_stage_end = nullptr;
                     return;
                 }
                 s.on_stage_end = [f = *f](std::size_t k) {
                     const py::gil_scoped_acquire locked;
                     f(k);
                 };
             })
        .def_property_readonly("stage", &Stepper::stage)
        .def_property_readonly("finished", &Stepper::finished)
        .def_property_readonly("time_step", &Stepper::time_step)
        .def_property_readonly("time", [](const Stepper& s) { return s.simulation().time(); })
        .def_property_readonly("steps", [](const Stepper& s) { return s.simulation().steps(); })
        .def_property_readonly("temperature", [](const Stepper& s) { return s.simulation().temperature(); })
        .def_property_readonly("neighbor_builds",
                               [](const Stepper& s) { return s.simulation().neighbor_builds(); })
        .def_property_readonly("relative_density",
                               [](const Stepper& s) {
                                   const sdem::Simulation& sim = s.simulation();
                                   return sim.solid_volume() / sim.rve_volume();
                               })
        .def_property_readonly("stage_names",
                               [](const Stepper& s) {
                                   std::vector<std::string> names;
                                   for (const auto& st : s.config().stages) names.push_back(st.name);
                                   return names;
                               })
        .def_property_readonly("material_names", &material_names)
        .def("view",
             [](py::object self, const std::string& name) -> py::array {
                 const auto& p = self.cast<const Stepper&>().simulation().particles();
                 if (name == "id") return scalar_view(p.id, self);
                 if (name == "material") return scalar_view(p.material, self);
                 if (name == "position") return vec3_view(p.x, self);
                 if (name == "velocity") return vec3_view(p.v, self);
                 if (name == "angular_velocity") return vec3_view(p.w, self);
                 if (name == "force") return vec3_view(p.f, self);
                 if (name == "radius") return scalar_view(p.radius, self);
                 throw py::key_error(name);
             })
        .def("contacts", &contacts)
        .def("particle_stress", &particle_stress);
}
