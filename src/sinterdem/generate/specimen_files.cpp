#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/output/vtu.hpp"

namespace sdem {

std::string specimen_csv(const std::vector<ParticleRecord>& particles) {
    std::string s = "id,material,x,y,z,radius\n";
    for (const auto& p : particles) {
        csv_append(s, p.id);
        csv_append(s, std::string_view(p.material));
        csv_append(s, p.position);
        csv_append(s, p.radius);
        csv_end_row(s);
    }
    return s;
}

std::string specimen_vtu(const std::vector<ParticleRecord>& particles, const Case& c) {
    std::vector<Vec3> points;
    VtuField radius{"radius", 1, {}};
    VtuIntField material{"material", 1, {}}, id{"id", 1, {}};
    for (const auto& p : particles) {
        points.push_back(p.position);
        radius.values.push_back(p.radius);
        material.values.push_back(c.material_index(p.material));
        id.values.push_back(p.id);
    }
    return points_vtu(points, {radius}, {material, id});
}

void write_specimen_files(RunFolder& folder, const std::vector<ParticleRecord>& particles, const Case& c) {
    folder.record("specimen.csv");
    write_file_atomically(folder.path("specimen.csv"), specimen_csv(particles));
    folder.record("specimen.vtu");
    write_file_atomically(folder.path("specimen.vtu"), specimen_vtu(particles, c));
}

}  // namespace sdem
