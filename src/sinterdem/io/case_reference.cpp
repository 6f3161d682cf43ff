// docs/case-reference.md, generated: the prose of the reference around one table per section of
// the schema (io/case_schema.cpp). `sinterdem schema --markdown` prints it; a unit test fails when
// the committed file differs.
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>

#include "sinterdem/io/case_schema.hpp"

namespace sdem::schema {

namespace {

// A table cell: '|' would end it.
std::string cell(std::string_view text) {
    std::string out;
    for (char ch : text) {
        if (ch == '|') out += '\\';
        out += ch;
    }
    return out;
}

std::string number_text(double v) {
    return fmt::format("{}", v);
}

template <class Config>
std::string type_text(const Key<Config>& k) {
    if (!k.type.empty()) return std::string(k.type);
    switch (k.kind) {
        case Kind::Number:
            return "float";
        case Kind::NumberOrAuto:
            return "float or `\"auto\"`";
        case Kind::Integer:
            return "integer";
        case Kind::Boolean:
            return "boolean";
        case Kind::String:
            return "string";
        case Kind::Choice: {
            std::string out;
            for (std::size_t i = 0; i < k.options.size(); ++i)
                out += fmt::format("{}`\"{}\"`",
                                   i == 0                      ? ""
                                   : i + 1 == k.options.size() ? " or "
                                                               : ", ",
                                   k.options[i]);
            return out;
        }
        case Kind::Vec3:
            return "3 floats";
        case Kind::Booleans3:
            return "3 booleans";
        case Kind::Numbers:
            return "float array";
        case Kind::Table:
            return "table";
        case Kind::TableArray:
            return "array of tables";
    }
    return {};
}

// The default as case.hpp sets it, unless the row says it in words.
template <class Config>
std::string default_text(const Key<Config>& k) {
    if (!k.fallback.empty()) return std::string(k.fallback);
    if (k.required) return "required";
    if constexpr (std::is_empty_v<Config>) {  // the root: sections only
        return "none";
    } else {
        static const Config d{};
        const Member<Config>& m = k.member;
        switch (k.kind) {
            case Kind::Number:
                if (m.number) return number_text(d.*m.number);
                if (m.optional_number && d.*m.optional_number) return number_text(*(d.*m.optional_number));
                return "none";
            case Kind::NumberOrAuto:
                return d.*m.optional_number ? number_text(*(d.*m.optional_number)) : "`\"auto\"`";
            case Kind::Integer:
                return m.integer ? fmt::format("{}", d.*m.integer) : fmt::format("{}", d.*m.unsigned_integer);
            case Kind::Boolean:
                return d.*m.boolean ? "true" : "false";
            case Kind::String:
                return (d.*m.string).empty() ? "none" : fmt::format("`\"{}\"`", d.*m.string);
            case Kind::Choice:
                return fmt::format("`\"{}\"`", k.options[static_cast<std::size_t>(k.get(d))]);
            case Kind::Vec3: {
                const Vec3& v = d.*m.vec3;
                return fmt::format("`[{}, {}, {}]`", v.x, v.y, v.z);
            }
            case Kind::Booleans3: {
                const std::array<bool, 3>& b = d.*m.booleans;
                return fmt::format("`[{}, {}, {}]`", b[0], b[1], b[2]);
            }
            case Kind::Numbers:
                return "`[]`";
            case Kind::Table:
            case Kind::TableArray:
                return "none";
        }
        return {};
    }
}

template <class Config>
std::string rows(const Table<Config>& t) {
    std::string out = "| key | type | default | unit | meaning |\n| --- | --- | --- | --- | --- |\n";
    for (const Key<Config>& k : t.keys) {
        std::string meaning;
        if (k.added) meaning += "**added**: ";
        const unsigned all = (1u << t.variants.size()) - 1u;
        if (!t.variants.empty() && (k.variants & all) != all) {  // a key of some variants only
            std::string only;
            for (std::size_t v = 0; v < t.variants.size(); ++v)
                if (k.variants >> v & 1u)
                    only += fmt::format("{}{}", only.empty() ? "" : ", ", t.variants[v].name);
            meaning += fmt::format("{} only: ", only);
        }
        meaning += k.doc;
        out += fmt::format("| `{}` | {} | {} | {} | {} |\n", k.name, cell(type_text(k)),
                           cell(default_text(k)), cell(k.unit), cell(meaning));
    }
    return out;
}

constexpr std::string_view kIntro = R"(# Case-file reference

A case is a TOML file. Unknown keys, wrong types and out-of-range values are errors (exit 2) that
name the file, the line, the key and what was expected. Integers are accepted where a float is
expected; not the reverse. Paths are relative to the case file. `inf` is a valid float. Keys
marked **added** are sinterdem's additions to the public interface; everything else is the
interface as specified and keeps working as written.

`sinterdem check CASE.toml` validates a case and prints it resolved (defaults filled in).

This file is generated from the case schema (`src/sinterdem/io/case_schema.cpp`), the tables the
reader, its messages and the writer of the resolved case are driven by:
`build/sinterdem schema --markdown > docs/case-reference.md` writes it, and a unit test fails when
the committed file differs. Edit the schema (or the prose in `src/sinterdem/io/case_reference.cpp`),
not this file.

## Top level

)";

constexpr std::string_view kInteraction =
    R"(Every pair of particle materials, and every particle material with every wall material, needs
one; a missing pair is an error that says which `[[interaction]]` to add.

)";

constexpr std::string_view kParticles =
    R"(Either `file = "particles.csv"`: columns `id,material,x,y,z,radius` and optionally
`vx,vy,vz` and `wx,wy,wz` (each triple complete or absent), header row required, found by name;
blank lines and `#` comments are skipped; errors name the file and line (short rows, non-numbers,
NaN/inf, radius ≤ 0, duplicate ids, unknown materials, a centre outside a wall, an overlap with a
wall or another particle above 0.5 of the smaller radius; docs/reliability.md lists every check) —
or `[particles.generate]` (specimen generation; docs/specimen-generation.md).

)";

constexpr std::string_view kSize =
    R"(`size = { distribution = "lognormal", ... }` or `{ distribution = "table", ... }`. Size
distributions are by volume, as laser-diffraction analysers report them: `median_diameter` is d50
by volume.

)";

constexpr std::string_view kWall = R"(
A wall is a contact partner of infinite radius and mass with the same contact law as particle
pairs. A pressure-controlled plane needs an area: `area` in its `[[wall]]` table, or, when omitted,
the cross-section of the case's cylinder wall.
)";

constexpr std::string_view kWallControl =
    R"(`walls.NAME = { ... }` in a `[[stage]]`: how wall NAME moves during the stage, exactly one of:
- `pressure = p` or `[p_start, p_end]`: Pa, servo-controlled along the plane normal (radially for
  a cylinder), ramped linearly over the stage, or over its first `ramp_time` seconds (**added**,
  s, > 0, at most the stage duration) and then held at `p_end`; `p_start` may be `"current"`
  (**added**): the ramp starts from the pressure the wall carries when the stage begins (its
  normal load over its pressure area), so a wall that was fixed lets go gradually instead of in
  one step (the main job's die in unloading: `pressure = ["current", 0.0], ramp_time = 900.0`);
- `velocity = [vx, vy, vz]`: m/s, prescribed translation;
- `radial_velocity = v`: **added**, cylinders only, m/s, rate of change of the radius.

)";

constexpr std::string_view kOutputs = R"(
## Outputs: what sinterdem adds

All documented files and columns are written as specified. In addition:
- `history.csv`: `time_step` (the step in use), `elastic_energy`, `kinetic_elastic_ratio` (the
  kinetic energy of the motion that is not the packing's mean affine flow, over the largest
  elastic energy so far),
  `unbalanced_force_ratio` (quasi-static diagnostics, docs/sintering.md), and for every wall `NAME_pressure` (normal load
  over the pressure area, Pa) and `NAME_position` (a plane's coordinate along its axis, a
  cylinder's radius); `rve`: which volume the row's `relative_density` and stresses use,
  `walls` (the space of the interface: walls, periodic box or particle extent) or `specimen` (the
  specimen's own volume once the walls let go; stage key `rve`).
- `snapshots/<stage>/particles.csv` and `.vtu`: `von_mises`; the VTU also carries `id` and
  `material` (index in the case's material list).
- `summary.json`: each snapshot's `rve` (as the history column); with `[output] elastic_probe`,
  `effective_elastic`: `young_modulus` [Pa] and `poisson_ratio` for uniaxial stress along the
  die axis (transversely isotropic reading of the two probes), `stage`, and `c33`, `c13`,
  `c11_plus_c12` [Pa], `isotropy` ((C11 + C12) / (C33 + C13), 1 for an isotropic medium),
  `axial_isotropic` and `lateral_isotropic` (`young_modulus`, `poisson_ratio` of each probe read as
  isotropic), `strain` (the probe amplitude), `relative_density` (of the probed state),
  `converged`, `max_unbalanced_force_ratio` (the worst a relaxation ended with), `steps` and
  `wall_seconds` (its cost);
  `time_step_min`, `time_step_max`, `mass_scaling_min`, `mass_scaling_mode`,
  `quasi_static` (the largest ratios, their limits, `stages_exceeding_limits`, and
  `walls_off_target`: one entry `{stage, wall, pressure, target, scale, failed}` per
  pressure-controlled wall that ended a stage more than `limits.wall_target` (0.05) of its scale
  off its target, `failed` when beyond `limits.wall_target_failure` (0.5), which stops the run;
  docs/reliability.md), `plausibility` (`max_pair_overlap`, `max_wall_overlap` as fractions of the
  smaller radius, `max_relative_density`, each with `..._at`: when, which particles or wall, and
  for the density its overlap margin; their `limits`), `threads`, `particles`, `neighbor_builds`, `neighbor_skin`, `time`; `status`
  (`"running"` while stages remain, then `"completed"`, `"interrupted"` or `"failed"`),
  `interrupted_by` (`"SIGINT"` or `"SIGTERM"`) and `error` (the failure's message) when they apply;
  `warnings`, the plausibility warnings of the input (a list of messages, empty when none;
  docs/reliability.md).
  `wall_seconds` counts all sessions of a resumed run.
  Every `{"count", "mean", "std", "min", "max"}` object also has `"p01"` and `"p99"`, the 1st and
  99th percentiles (`null` with the others when `count` is 0): linear interpolation between order
  statistics, Q(p) = x_k + (h − k)(x_{k+1} − x_k) at h = (n − 1) p, k = ⌊h⌋ of the sorted sample
  (numpy's default `percentile`). Each snapshot has `"neck_stress_active"` beside `"neck_stress"`,
  of the same form: `"neck_stress"` counts all necks and bonds, `"neck_stress_active"` only the
  necks that have not reached equilibrium, the population the paper evaluates Eq. 9–12 over
  (its Section 3.3).
- `snapshots/<stage>/necks.csv`: `population`, `active` (a neck below its equilibrium radius
  a_max = r_min sin(Ψ/2), Eq. 8), `equilibrium` (a neck that has reached it) or `bond` (a sintered
  pair below its sintering onset). `snapshots/<stage>/necks.vtu` carries the same population as
  the integer cell field `population`: 1 active, 2 equilibrium, 3 bond (one cell per row of
  necks.csv, in its order).
- `case.toml`, the resolved case, reruns to the same results (history.csv, track.csv and the
  snapshots byte-identical): `time_step` and `mass_scaling` stay `"auto"` when they were (their
  values at the start are in comments at the top), the neighbour skin is the number the run used,
  and a generated specimen is named `specimen.csv`, relative to the run folder.
- `checkpoint/checkpoint.bin`: the latest checkpoint, a binary file (format in docs/reliability.md).
- `.sinterdem-run.json`: the manifest of the files this run wrote; `--force` deletes only those.
)";

}  // namespace

std::string case_reference_markdown() {
    std::string md(kIntro);
    md += rows(root_schema());
    md += "\n## `[simulation]`\n\n" + rows(simulation_schema());
    md += "\n## `[domain]` (optional)\n\n" + rows(domain_schema());
    md += "\n## `[[material]]` (at least one; walls use materials too)\n\n" + rows(material_schema());
    md += "\n## `[[interaction]]` (one per unordered pair of materials that can touch)\n\n";
    md += std::string(kInteraction) + rows(interaction_schema());
    md += "\n### `[interaction.sintering]` (optional: this pair sinters)\n\n";
    md += "The sintering model is described in docs/sintering.md.\n\n" + rows(sintering_schema());
    md += "\n### `[interaction.bond]` (optional: this pair's bonds can break)\n\n";
    md += "The failure model is described in docs/cracks.md.\n\n" + rows(bond_schema());
    md += "\n## `[particles]`\n\n" + std::string(kParticles) + rows(particles_schema());
    md += "\n### `[particles.generate]`\n\nHow the specimen is built: docs/specimen-generation.md.\n\n" +
          rows(generate_schema());
    md += "\n### `[[particles.generate.phase]]` (at least one)\n\n" + rows(phase_schema());
    md += "\n### `size` (inline table of a phase)\n\n" + std::string(kSize) + rows(size_schema());
    md += "\n## `[[wall]]`\n\n" + rows(wall_schema()) + std::string(kWall);
    md += "\n## `[[stage]]` (at least one; run in order)\n\n" + rows(stage_schema());
    md += "\n### Wall motion\n\n" + std::string(kWallControl) + rows(wall_control_schema());
    md += "\n## `[output]`\n\n" + rows(output_schema());
    md += kOutputs;
    return md;
}

}  // namespace sdem::schema
