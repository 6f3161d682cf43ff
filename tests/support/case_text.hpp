// TOML blocks for the tests' case files, so that a test writes only what it varies:
//
//     const std::string text = "[simulation]\ntime_step = 1e-6\n\n" + casetext::niAl() +
//         casetext::rigid_steel() + casetext::interaction("NiAl", "NiAl") +
//         casetext::interaction("NiAl", "steel", "0.1") + casetext::particle_file("p.csv") +
//         casetext::floor_plane() + "[[stage]]\nname = \"hold\"\nduration = 1e-6\n";
//
// Values are TOML text as written in the file ("7850" and "7850.0" differ for the reader's
// line-exact tests). Every block ends with a blank line. Materials: SI units, the paper's NiAl
// and Al2O3, and steel as rigid tooling.
#pragma once

#include <string>

namespace casetext {

inline std::string quoted(const std::string& s) {
    return "\"" + s + "\"";
}

inline std::string material(const std::string& name, const std::string& density,
                            const std::string& young_modulus, const std::string& poisson_ratio,
                            const std::string& extra_lines = "") {
    return "[[material]]\nname = " + quoted(name) + "\ndensity = " + density +
           "\nyoung_modulus = " + young_modulus + "\npoisson_ratio = " + poisson_ratio + "\n" + extra_lines +
           "\n";
}
inline std::string niAl(const std::string& extra_lines = "") {
    return material("NiAl", "5910.0", "183e9", "0.34", extra_lines);
}
inline std::string al2o3() {
    return material("Al2O3", "3970.0", "404e9", "0.232");
}
inline std::string rigid_steel(const std::string& density = "7850.0") {
    return material("steel", density, "inf", "0.3");
}

// One [[interaction]]; `damping` is its restitution or damping_ratio line.
inline std::string interaction(const std::string& a, const std::string& b,
                               const std::string& friction = "0.3",
                               const std::string& damping = "restitution = 0.5") {
    return "[[interaction]]\nmaterials = [" + quoted(a) + ", " + quoted(b) + "]\nfriction = " + friction +
           "\n" + damping + "\n\n";
}

inline std::string particle_file(const std::string& path) {
    return "[particles]\nfile = " + quoted(path) + "\n\n";
}

inline std::string plane(const std::string& name, const std::string& point, const std::string& normal,
                         const std::string& material = "steel", const std::string& extra_lines = "") {
    return "[[wall]]\nname = " + quoted(name) + "\ntype = \"plane\"\npoint = " + point +
           "\nnormal = " + normal + "\nmaterial = " + quoted(material) + "\n" + extra_lines + "\n";
}
inline std::string floor_plane(const std::string& material = "steel") {
    return plane("floor", "[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]", material);
}
inline std::string cylinder(const std::string& name, const std::string& point, const std::string& axis,
                            const std::string& radius, const std::string& material = "steel",
                            const std::string& extra_lines = "") {
    return "[[wall]]\nname = " + quoted(name) + "\ntype = \"cylinder\"\npoint = " + point +
           "\naxis = " + axis + "\nradius = " + radius + "\nmaterial = " + quoted(material) + "\n" +
           extra_lines + "\n";
}

// A minimal valid case: material "m" (steel-like, 7800 kg/m^3, 200 GPa) from `particles` resting on
// a plane floor of the same material, with a 1 µs step; `simulation_lines` go into [simulation].
// Callers append their [[stage]] and [output] tables.
inline std::string floor_case_head(const std::string& particles = "p.csv",
                                   const std::string& simulation_lines = "") {
    return "[simulation]\ntime_step = 1e-6\n" + simulation_lines + material("m", "7800.0", "2e11", "0.3") +
           interaction("m", "m") + particle_file(particles) + floor_plane("m");
}

}  // namespace casetext
