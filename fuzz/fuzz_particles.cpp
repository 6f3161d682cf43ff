// libFuzzer target: the particle CSV reader (io/particle_file.hpp) on arbitrary bytes, then the
// placement checks (io/particle_placement.hpp) of what it accepted: in free space, in a periodic
// box and against a floor and a die. Bad input may only throw InputError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "sinterdem/core/error.hpp"
#include "sinterdem/io/particle_file.hpp"
#include "sinterdem/io/particle_placement.hpp"

namespace {

void check_placement(sdem::Case& c) {
    try {
        sdem::check_particle_placement(c);
    } catch (const sdem::InputError&) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    sdem::Case c;
    c.path = "case.toml";
    c.particles.file = "particles.csv";
    try {
        c.particles.records = sdem::parse_particle_file(
            std::string_view(reinterpret_cast<const char*>(data), size), c.particles.file);
    } catch (const sdem::InputError&) {
        return 0;
    }
    check_placement(c);

    c.domain.present = true;
    c.domain.min = {-1e-4, -1e-4, -1e-4};
    c.domain.max = {1e-4, 1e-4, 1e-4};
    c.domain.periodic = {true, true, false};
    check_placement(c);

    c.domain = {};
    sdem::WallConfig floor;
    floor.name = "floor";
    floor.normal = {0, 0, 1};
    sdem::WallConfig die;
    die.name = "die";
    die.type = sdem::WallConfig::Type::Cylinder;
    die.axis = {0, 0, 1};
    die.radius = 1e-4;
    c.walls = {floor, die};
    check_placement(c);
    return 0;
}
