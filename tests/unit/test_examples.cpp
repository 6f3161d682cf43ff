// The shipped examples are valid cases, and the hot-pressing study is the paper's (Nosewicz et al.
// 2020, Section 3 and Table 1): stage names and timeline, materials, sintering data, >= 5000
// generated particles in a cylindrical die.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "sinterdem/io/case.hpp"
#include "sinterdem/io/case_reader.hpp"

namespace {

const std::string kExamples = std::string(SINTERDEM_SOURCE_DIR) + "/examples";

TEST(Examples, EveryExampleCaseIsValid) {
    int cases = 0;
    for (const auto& e : std::filesystem::directory_iterator(kExamples)) {
        if (e.path().extension() != ".toml") continue;
        ++cases;
        EXPECT_NO_THROW(sdem::read_case(e.path().string())) << e.path();
    }
    EXPECT_GE(cases, 3);
}

const sdem::InteractionConfig& pair(const sdem::Case& c, const std::string& a, const std::string& b) {
    for (const auto& ic : c.interactions)
        if ((ic.material_a == a && ic.material_b == b) || (ic.material_a == b && ic.material_b == a))
            return ic;
    throw std::runtime_error("no interaction " + a + "-" + b);
}

TEST(Examples, HotPressingStudyIsThePapers) {
    const sdem::Case c = sdem::read_case(kExamples + "/niAl_al2o3_hot_pressing.toml");
    // Stages and the 33/125/155/293/330 min timeline: 15 K/min up to 1673 K, 10 K/min down.
    const char* names[] = {"loading", "heating", "sintering", "cooling", "unloading"};
    const double ends_min[] = {33, 125, 155, 293, 330};
    ASSERT_EQ(c.stages.size(), 5u);
    double t = 0.0;
    for (std::size_t k = 0; k < 5; ++k) {
        EXPECT_EQ(c.stages[k].name, names[k]);
        t += c.stages[k].duration;
        EXPECT_NEAR(t / 60.0, ends_min[k], 1e-9) << names[k];
    }
    EXPECT_NEAR((c.stages[1].temperature_end - c.stages[1].temperature_start) / (c.stages[1].duration / 60.0),
                15.0, 1e-9);
    EXPECT_NEAR((c.stages[3].temperature_start - c.stages[3].temperature_end) / (c.stages[3].duration / 60.0),
                10.0, 1e-9);
    EXPECT_EQ(c.stages[2].temperature_start, 1673.0);
    EXPECT_EQ(c.stages[2].temperature_end, 1673.0);
    for (std::size_t k = 1; k < 4; ++k) EXPECT_EQ(c.stages[k].walls.at("punch").pressure_end, 30e6);
    EXPECT_EQ(c.stages[0].walls.at("punch").pressure_end, 30e6);
    EXPECT_EQ(c.stages[4].walls.at("punch").pressure_end, 0.0);
    // The die lets go as a ramp from the radial load it carries after cooling, with the punch.
    EXPECT_TRUE(c.stages[4].walls.at("die").pressure_from_current);
    EXPECT_EQ(c.stages[4].walls.at("die").pressure_end, 0.0);
    EXPECT_EQ(c.stages[4].walls.at("die").ramp_time, c.stages[4].walls.at("punch").ramp_time);
    EXPECT_TRUE(c.output.elastic_probe);
    // Table 1.
    const auto& nial = c.materials.at(c.material_index("NiAl"));
    const auto& alumina = c.materials.at(c.material_index("Al2O3"));
    EXPECT_EQ(nial.young_modulus, 183e9);
    EXPECT_EQ(nial.poisson_ratio, 0.34);
    EXPECT_EQ(nial.density, 5910.0);
    EXPECT_EQ(nial.thermal_expansion, 11.5e-6);
    EXPECT_EQ(alumina.young_modulus, 404e9);
    EXPECT_EQ(alumina.poisson_ratio, 0.232);
    EXPECT_EQ(alumina.density, 3970.0);
    EXPECT_EQ(alumina.thermal_expansion, 7.4e-6);
    const auto& nn = *pair(c, "NiAl", "NiAl").sintering;
    const auto& aa = *pair(c, "Al2O3", "Al2O3").sintering;
    const auto& na = *pair(c, "NiAl", "Al2O3").sintering;
    EXPECT_EQ(nn.atomic_volume, 1.20e-29);
    EXPECT_EQ(aa.atomic_volume, 8.47e-30);
    EXPECT_EQ(na.atomic_volume, 9.01e-30);
    EXPECT_EQ(nn.diffusion_prefactor, 2.55e-5);
    EXPECT_EQ(aa.diffusion_prefactor, 9.751);
    EXPECT_EQ(na.diffusion_prefactor, 3e-2);
    EXPECT_EQ(nn.activation_enthalpy, 185e3);
    EXPECT_EQ(aa.activation_enthalpy, 389e3);
    EXPECT_EQ(na.activation_enthalpy, 280e3);
    for (const auto* s : {&nn, &aa, &na}) EXPECT_EQ(s->grain_boundary_width, 0.5e-9);
    EXPECT_EQ(nn.dihedral_angle, 147.0);
    EXPECT_EQ(aa.dihedral_angle, 127.0);
    EXPECT_EQ(na.dihedral_angle, 135.0);
    EXPECT_EQ(nn.surface_energy, 1.57);
    EXPECT_EQ(aa.surface_energy, 1.28);
    EXPECT_TRUE(nn.driving_force);
    EXPECT_TRUE(aa.driving_force);
    EXPECT_FALSE(na.driving_force);  // the paper neglects Eq. 7 between NiAl and Al2O3
    // Specimen: at least 5000 generated particles, 80/20 by volume, in a cylindrical die.
    ASSERT_TRUE(c.particles.generate.has_value());
    EXPECT_GE(c.particles.generate->count, 5000);
    EXPECT_EQ(c.particles.generate->container, sdem::GenerateConfig::Container::Die);
    bool die = false;
    for (const auto& w : c.walls) die |= w.type == sdem::WallConfig::Type::Cylinder;
    EXPECT_TRUE(die);
}

}  // namespace
