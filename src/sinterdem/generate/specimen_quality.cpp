#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "sinterdem/generate/container.hpp"
#include "sinterdem/generate/size_distribution.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/neighbor/cell_grid.hpp"

namespace sdem {

using generation::box_container;
using generation::Container;
using generation::find_die;
using generation::slab_count;
using generation::sphere_volume;

namespace {

// Gap, relative to the smaller radius, below which two particles count as in contact for the
// coordination number and the fabric.
constexpr double kNearGap = 1e-2;

// Volume of the part of a sphere (centre t0 along an axis, radius r) between t = a and t = b.
double sphere_slice_volume(double t0, double r, double a, double b) {
    const double lo = std::clamp(a - t0, -r, r), hi = std::clamp(b - t0, -r, r);
    if (hi <= lo) return 0.0;
    auto f = [r](double h) { return kPi * (r * r * h - h * h * h / 3.0); };
    return f(hi) - f(lo);
}

// Eigenvalues of a symmetric 3x3 matrix, descending (cyclic Jacobi).
std::array<double, 3> symmetric_eigenvalues(Mat3 a) {
    for (int sweep = 0; sweep < 50; ++sweep) {
        const double off = a.m[0][1] * a.m[0][1] + a.m[0][2] * a.m[0][2] + a.m[1][2] * a.m[1][2];
        if (off < 1e-30 * (a.trace() * a.trace() + 1e-300)) break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (a.m[p][q] == 0.0) continue;
                const double theta = (a.m[q][q] - a.m[p][p]) / (2.0 * a.m[p][q]);
                const double t =
                    (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double cs = 1.0 / std::sqrt(t * t + 1.0), sn = t * cs;
                Mat3 b = a;
                for (int k = 0; k < 3; ++k) {
                    b.m[k][p] = cs * a.m[k][p] - sn * a.m[k][q];
                    b.m[k][q] = sn * a.m[k][p] + cs * a.m[k][q];
                }
                a = b;
                for (int k = 0; k < 3; ++k) {
                    b.m[p][k] = cs * a.m[p][k] - sn * a.m[q][k];
                    b.m[q][k] = sn * a.m[p][k] + cs * a.m[q][k];
                }
                a = b;
            }
    }
    std::array<double, 3> ev{a.m[0][0], a.m[1][1], a.m[2][2]};
    std::sort(ev.begin(), ev.end(), std::greater<>());
    return ev;
}

nlohmann::json quantiles_json(const VolumeQuantiles& q) {
    return {{"d10", q.d10}, {"d50", q.d50}, {"d90", q.d90}};
}

}  // namespace

nlohmann::json specimen_quality(const std::vector<ParticleRecord>& particles, const Case& c,
                                const GenerateConfig* request) {
    if (!request && c.particles.generate) request = &*c.particles.generate;
    nlohmann::json q;
    const std::size_t n = particles.size();
    q["count"] = n;

    std::optional<Container> box;
    const bool want_die = request ? request->container == GenerateConfig::Container::Die : true;
    if (want_die) box = find_die(c);
    if (!box && c.domain.present) box = box_container(c);
    if (!box && !want_die) box = find_die(c);

    double solid = 0.0;
    for (const auto& p : particles) solid += sphere_volume(p.radius);
    q["solid_volume"] = solid;
    if (box) {
        q["container"] = box->die ? "die" : "box";
        q["container_volume"] = box->volume();
        q["relative_density"] = solid / box->volume();
        if (box->die)
            q["die"] = {{"radius", box->radius}, {"height", box->height}};
        else
            q["box"] = {{"min", {c.domain.min.x, c.domain.min.y, c.domain.min.z}},
                        {"max", {c.domain.max.x, c.domain.max.y, c.domain.max.z}}};
    }
    if (request) q["target_relative_density"] = request->relative_density;

    // Contacts through the engine's cell grid: pairs with a gap below zero (overlap > 0).
    PeriodicBox pbox;
    if (box && !box->die) {
        pbox.lo = c.domain.min;
        pbox.hi = c.domain.max;
        pbox.periodic = {true, true, true};
    }
    std::vector<Vec3> x(n);
    std::vector<double> r(n);
    std::vector<int> mat(n);
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = particles[i].position;
        pbox.wrap(x[i]);
        r[i] = particles[i].radius;
        mat[i] = c.material_index(particles[i].material);
        r_max = std::max(r_max, r[i]);
    }
    CellGrid grid = make_grid(pbox, x, 2.0 * r_max);
    const std::vector<std::uint32_t> order = sort_by_cell(grid, x);
    std::vector<Vec3> xs(n);
    std::vector<double> rs(n);
    for (std::size_t k = 0; k < n; ++k) {
        xs[k] = x[order[k]];
        rs[k] = r[order[k]];
    }
    // Contacts: overlapping pairs (those the engine sees at the start of a run) and, since a
    // relaxed packing below its jamming density leaves neighbours a hair apart rather than
    // pressed together, near contacts with a gap below kNearGap of the smaller radius.
    PairList pairs;
    build_pair_list(grid, pbox, xs, rs, kNearGap * r_max, pairs);
    const auto shifts = pbox.shifts();
    Mat3 fabric, near_fabric;
    std::size_t contacts = 0, near = 0;
    double overlap_sum = 0.0, overlap_max = 0.0;
    std::vector<int> touching(n, 0), near_touching(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = pairs.begin[i]; k < pairs.begin[i + 1]; ++k) {
            const std::uint32_t j = pairs.partner[k];
            const Vec3 d = xs[j] + shifts[pairs.image[k]] - xs[i];
            const double dist = norm(d);
            if (!(dist > 0.0)) continue;
            const Vec3 nrm = (1.0 / dist) * d;
            const double rel = (rs[i] + rs[j] - dist) / std::min(rs[i], rs[j]);
            if (rel > -kNearGap) {
                add_outer(near_fabric, nrm, nrm);
                ++near;
                ++near_touching[i];
                ++near_touching[j];
            }
            if (rel <= 0.0) continue;
            add_outer(fabric, nrm, nrm);
            overlap_sum += rel;
            overlap_max = std::max(overlap_max, rel);
            ++contacts;
            ++touching[i];
            ++touching[j];
        }
    std::size_t wall_contacts = 0, floating = 0, near_floating = 0;
    for (std::size_t i = 0; i < n; ++i) {
        int wc = 0;
        if (box && box->die) {
            const Vec3 l = box->to_local(xs[i]);
            wc += std::hypot(l.x, l.y) + rs[i] > box->radius;
            wc += l.z < rs[i];
            wc += l.z > box->height - rs[i];
        }
        wall_contacts += static_cast<std::size_t>(wc);
        floating += touching[i] + wc == 0;
        near_floating += near_touching[i] + wc == 0;
    }
    auto fabric_json = [](Mat3 f, std::size_t count) {
        nlohmann::json fj;
        f *= 1.0 / static_cast<double>(count);
        const auto ev = symmetric_eigenvalues(f);
        double dev = 0.0;
        for (double v : ev) dev = std::max(dev, std::abs(v - 1.0 / 3.0));
        fj["contacts"] = count;
        fj["eigenvalues"] = {ev[0], ev[1], ev[2]};
        fj["max_deviation"] = dev;
        fj["tensor"] = nlohmann::json::array();
        for (int a = 0; a < 3; ++a) fj["tensor"].push_back({f.m[a][0], f.m[a][1], f.m[a][2]});
        return fj;
    };
    const double nd = std::max<double>(1.0, static_cast<double>(n));
    q["near_contact_gap"] = kNearGap;
    q["near_contacts"] = near;
    q["coordination_number"] = 2.0 * static_cast<double>(near) / nd;
    q["coordination_number_touching"] = 2.0 * static_cast<double>(contacts) / nd;
    q["floating_fraction"] = static_cast<double>(near_floating) / nd;
    q["floating_fraction_touching"] = static_cast<double>(floating) / nd;
    if (near) q["fabric"] = fabric_json(near_fabric, near);
    if (contacts) q["fabric_touching"] = fabric_json(fabric, contacts);
    q["contacts"] = contacts;
    q["wall_contacts"] = wall_contacts;
    q["overlap"] = {{"mean", contacts ? overlap_sum / static_cast<double>(contacts) : 0.0},
                    {"max", overlap_max}};

    // Materials present, in the case's order.
    std::vector<int> present;
    for (int m : mat)
        if (m >= 0 && std::find(present.begin(), present.end(), m) == present.end()) present.push_back(m);
    std::sort(present.begin(), present.end());
    std::vector<double> mat_volume(c.materials.size(), 0.0);
    for (std::size_t i = 0; i < n; ++i)
        if (mat[i] >= 0) mat_volume[mat[i]] += sphere_volume(r[i]);
    auto target_fraction = [&](int m) {
        if (request)
            for (const auto& ph : request->phases)
                if (ph.material == c.materials[m].name) return ph.volume_fraction;
        return solid > 0.0 ? mat_volume[m] / solid : 0.0;
    };

    // Phase volume fraction in slabs along the container's axes (exact sphere-slab volumes).
    if (box && present.size() > 0) {
        const int ns = slab_count(n);
        const Vec3 lo = box->lo(), hi = box->hi();
        nlohmann::json slabs;
        slabs["count"] = ns;
        slabs["axes"] =
            box->die ? nlohmann::json{"die e1", "die e2", "die axis"} : nlohmann::json{"x", "y", "z"};
        double max_dev = 0.0;
        const char* names[3] = {"axis0", "axis1", "axis2"};
        for (int a = 0; a < 3; ++a) {
            const double w = (hi[a] - lo[a]) / ns;
            std::vector<double> total(ns, 0.0), by(std::size_t(ns) * c.materials.size(), 0.0);
            for (std::size_t i = 0; i < n; ++i) {
                if (mat[i] < 0) continue;
                const double t0 = box->to_local(x[i])[a];
                for (int s = 0; s < ns; ++s) {
                    double v = 0.0;
                    for (int img = (box->die ? 0 : -1); img <= (box->die ? 0 : 1); ++img)
                        v += sphere_slice_volume(t0 + img * (hi[a] - lo[a]), r[i], lo[a] + s * w,
                                                 lo[a] + (s + 1) * w);
                    total[s] += v;
                    by[std::size_t(mat[i]) * ns + s] += v;
                }
            }
            nlohmann::json axis;
            for (int m : present) {
                nlohmann::json fr = nlohmann::json::array();
                for (int s = 0; s < ns; ++s) {
                    const double f = total[s] > 0.0 ? by[std::size_t(m) * ns + s] / total[s] : 0.0;
                    fr.push_back(f);
                    if (present.size() > 1) max_dev = std::max(max_dev, std::abs(f - target_fraction(m)));
                }
                axis[c.materials[m].name] = fr;
            }
            slabs[names[a]] = axis;
        }
        slabs["max_deviation"] = max_dev;
        q["phase_slabs"] = slabs;
    }

    // Size distributions.
    nlohmann::json phases = nlohmann::json::object();
    for (int m : present) {
        std::vector<double> d;
        for (std::size_t i = 0; i < n; ++i)
            if (mat[i] == m) d.push_back(2.0 * r[i]);
        nlohmann::json pj;
        pj["count"] = d.size();
        pj["volume_fraction"] = solid > 0.0 ? mat_volume[m] / solid : 0.0;
        const VolumeQuantiles got = sample_volume_quantiles(d);
        pj["achieved"] = quantiles_json(got);
        if (request)
            for (const auto& ph : request->phases)
                if (ph.material == c.materials[m].name) {
                    pj["target_volume_fraction"] = ph.volume_fraction;
                    const VolumeQuantiles want = SizeDistribution(ph.size).volume_quantiles();
                    pj["requested"] = quantiles_json(want);
                    pj["d50_relative_error"] = got.d50 / want.d50 - 1.0;
                }
        phases[c.materials[m].name] = pj;
    }
    q["phases"] = phases;
    return q;
}

std::string quality_summary(const nlohmann::json& q) {
    std::string s;
    auto num = [&](const char* key) { return q.contains(key) ? q[key].get<double>() : std::nan(""); };
    s += fmt::format("specimen: {} particles, relative density {:.4f}", q["count"].get<std::size_t>(),
                     num("relative_density"));
    if (q.contains("target_relative_density"))
        s += fmt::format(" (target {:.4f})", num("target_relative_density"));
    s += fmt::format(", overlap mean {:.2e} max {:.2e} (of the smaller radius)\n",
                     q["overlap"]["mean"].get<double>(), q["overlap"]["max"].get<double>());
    s += fmt::format(
        "specimen: coordination number {:.3f} (gap < {:g} of the smaller radius; {:.3f} overlapping), "
        "{:.1f} % without contact\n",
        num("coordination_number"), num("near_contact_gap"), num("coordination_number_touching"),
        100.0 * num("floating_fraction"));
    if (q.contains("fabric")) {
        const auto& ev = q["fabric"]["eigenvalues"];
        s += fmt::format(
            "specimen: fabric eigenvalues {:.4f} {:.4f} {:.4f} (max deviation from 1/3: {:.4f})\n",
            ev[0].get<double>(), ev[1].get<double>(), ev[2].get<double>(),
            q["fabric"]["max_deviation"].get<double>());
    }
    if (q.contains("phase_slabs"))
        s += fmt::format("specimen: phase volume fraction in {} slabs per axis: max deviation {:.4f}\n",
                         q["phase_slabs"]["count"].get<int>(),
                         q["phase_slabs"]["max_deviation"].get<double>());
    for (auto& [name, p] : q["phases"].items()) {
        s += fmt::format("specimen: {}: {} particles, {:.4f} of the solid", name,
                         p["count"].get<std::size_t>(), p["volume_fraction"].get<double>());
        if (p.contains("target_volume_fraction"))
            s += fmt::format(" (target {:.4f})", p["target_volume_fraction"].get<double>());
        const auto& a = p["achieved"];
        s += fmt::format("; d10/d50/d90 by volume {:.3g}/{:.3g}/{:.3g} um", 1e6 * a["d10"].get<double>(),
                         1e6 * a["d50"].get<double>(), 1e6 * a["d90"].get<double>());
        if (p.contains("requested")) {
            const auto& w = p["requested"];
            s += fmt::format(" (requested {:.3g}/{:.3g}/{:.3g})", 1e6 * w["d10"].get<double>(),
                             1e6 * w["d50"].get<double>(), 1e6 * w["d90"].get<double>());
        }
        s += "\n";
    }
    return s;
}

}  // namespace sdem
