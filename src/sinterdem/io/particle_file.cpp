#include "sinterdem/io/particle_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <unordered_map>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"

namespace sdem {

namespace {

enum Column : int { kId, kMaterial, kX, kY, kZ, kRadius, kVx, kVy, kVz, kWx, kWy, kWz, kColumnCount };

constexpr std::array<std::string_view, kColumnCount> kColumnNames{
    "id", "material", "x", "y", "z", "radius", "vx", "vy", "vz", "wx", "wy", "wz"};
constexpr int kRequiredColumns = kRadius + 1;  // id .. radius

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

// Splits a line at its commas. A field may be quoted as RFC 4180 and as sinterdem writes a
// material name holding a comma or a quote: "Ni,Al", "say ""hi""" (a quoted field stays on
// one line). Blanks around a field are dropped, inside the quotes kept. Returns an empty string
// or the reason the line cannot be split.
std::string split_fields(std::string_view line, std::vector<std::string>& fields) {
    fields.clear();
    std::size_t i = 0;
    auto blank = [&](std::size_t k) {
        return k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r');
    };
    for (;;) {
        while (blank(i)) ++i;
        std::string field;
        if (i < line.size() && line[i] == '"') {
            const std::size_t open = i++;
            for (;;) {
                if (i >= line.size())
                    return fmt::format("the quoted field opened at column {} is not closed on its line",
                                       open + 1);
                if (line[i] == '"') {
                    if (i + 1 < line.size() && line[i + 1] == '"') {
                        field += '"';
                        i += 2;
                        continue;
                    }
                    ++i;
                    break;
                }
                field += line[i++];
            }
            while (blank(i)) ++i;
            if (i < line.size() && line[i] != ',')
                return fmt::format(
                    "the quoted field opened at column {} goes on after its closing quote (a quote "
                    "inside a quoted field is written twice, \"\")",
                    open + 1);
        } else {
            const std::size_t comma = std::min(line.find(',', i), line.size());
            field = std::string(trim(line.substr(i, comma - i)));
            i = comma;
        }
        fields.push_back(std::move(field));
        if (i >= line.size()) return {};
        ++i;  // the comma
    }
}

// Whole-field parse; from_chars rejects a leading '+', which other writers may emit.
bool parse_double(std::string_view s, double& v) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return false;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && end == s.data() + s.size();
}

bool parse_int(std::string_view s, std::int64_t& v) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return false;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && end == s.data() + s.size();
}

std::string column_list(int first, int last) {
    std::string out;
    for (int k = first; k < last; ++k) {
        if (!out.empty()) out += ", ";
        out += kColumnNames[static_cast<std::size_t>(k)];
    }
    return out;
}

[[noreturn]] void fail(const std::string& path, int line, std::string_view key, const std::string& message) {
    throw InputError(input_error_message(path, line, std::string(key), message));
}

}  // namespace

std::vector<ParticleRecord> read_particle_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, 0, "", "cannot open the particle file for reading");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) fail(path, 0, "", "cannot read the particle file");
    return parse_particle_file(text, path);
}

std::vector<ParticleRecord> parse_particle_file(std::string_view text, const std::string& path) {
    // Spreadsheet programs often start CSV files with a UTF-8 byte-order mark.
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);

    std::array<int, kColumnCount> column;  // field index of each known column, -1 if absent
    column.fill(-1);
    std::size_t field_count = 0;
    bool have_header = false;
    std::vector<ParticleRecord> records;
    std::unordered_map<std::int64_t, int> line_of_id;

    std::vector<std::string> fields;
    int line_no = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string_view::npos) eol = text.size();
        std::string_view line = trim(text.substr(pos, eol - pos));
        pos = eol + 1;
        ++line_no;
        if (line.empty() || line.front() == '#') continue;

        if (const std::string bad = split_fields(line, fields); !bad.empty()) fail(path, line_no, "", bad);
        if (!have_header) {
            double number = 0.0;
            if (parse_double(fields.front(), number))
                fail(path, line_no, "",
                     fmt::format("the first line must be a header row naming the columns ({}[,{}]), "
                                 "but it holds data",
                                 column_list(0, kRequiredColumns),
                                 column_list(kRequiredColumns, kColumnCount)));
            for (std::size_t f = 0; f < fields.size(); ++f) {
                std::string_view name = fields[f];
                if (name.empty())
                    fail(path, line_no, "",
                         fmt::format("the header row has an empty column name as field {} (a stray comma?); "
                                     "expected column names from {}",
                                     f + 1, column_list(0, kColumnCount)));
                int known = -1;
                for (int k = 0; k < kColumnCount; ++k)
                    if (kColumnNames[static_cast<std::size_t>(k)] == name) known = k;
                if (known < 0)
                    fail(path, line_no, name,
                         fmt::format("unknown column in the header row; the allowed columns are {}",
                                     column_list(0, kColumnCount)));
                if (column[static_cast<std::size_t>(known)] >= 0)
                    fail(path, line_no, name, "the header row names this column twice");
                column[static_cast<std::size_t>(known)] = static_cast<int>(f);
            }
            for (int k = 0; k < kRequiredColumns; ++k)
                if (column[static_cast<std::size_t>(k)] < 0)
                    fail(path, line_no, kColumnNames[static_cast<std::size_t>(k)],
                         fmt::format("the header row lacks this required column (required: {})",
                                     column_list(0, kRequiredColumns)));
            for (int first : {static_cast<int>(kVx), static_cast<int>(kWx)}) {
                int present = 0;
                for (int k = first; k < first + 3; ++k) present += column[static_cast<std::size_t>(k)] >= 0;
                if (present != 0 && present != 3)
                    for (int k = first; k < first + 3; ++k)
                        if (column[static_cast<std::size_t>(k)] < 0)
                            fail(path, line_no, kColumnNames[static_cast<std::size_t>(k)],
                                 fmt::format("the header row lacks this column: columns {} come together or "
                                             "not at all",
                                             column_list(first, first + 3)));
            }
            field_count = fields.size();
            have_header = true;
            continue;
        }

        if (fields.size() != field_count)
            fail(path, line_no, "",
                 fmt::format("expected {} comma-separated fields as in the header row, got {}", field_count,
                             fields.size()));
        auto field = [&](int k) {
            return std::string_view(fields[static_cast<std::size_t>(column[static_cast<std::size_t>(k)])]);
        };
        auto number = [&](int k, std::string_view expected) {
            double v = 0.0;
            std::string_view s = field(k);
            if (!parse_double(s, v) || !std::isfinite(v))
                fail(path, line_no, kColumnNames[static_cast<std::size_t>(k)],
                     fmt::format("expected {}, got '{}'", expected, s));
            return v;
        };

        ParticleRecord r;
        r.line = line_no;
        if (!parse_int(field(kId), r.id))
            fail(path, line_no, "id", fmt::format("expected an integer particle id, got '{}'", field(kId)));
        auto [seen, inserted] = line_of_id.emplace(r.id, line_no);
        if (!inserted)
            fail(path, line_no, "id",
                 fmt::format("duplicate particle id {}, already used on line {}", r.id, seen->second));
        r.material = std::string(field(kMaterial));
        if (r.material.empty())
            fail(path, line_no, "material", "expected a material name, got an empty field");
        r.position = {number(kX, "a finite number (m)"), number(kY, "a finite number (m)"),
                      number(kZ, "a finite number (m)")};
        r.radius = number(kRadius, "a finite number > 0 (m)");
        if (!(r.radius > 0.0))
            fail(path, line_no, "radius",
                 fmt::format("expected a finite number > 0 (m), got '{}'", field(kRadius)));
        if (column[kVx] >= 0)
            r.velocity = {number(kVx, "a finite number (m/s)"), number(kVy, "a finite number (m/s)"),
                          number(kVz, "a finite number (m/s)")};
        if (column[kWx] >= 0)
            r.angular_velocity = {number(kWx, "a finite number (rad/s)"),
                                  number(kWy, "a finite number (rad/s)"),
                                  number(kWz, "a finite number (rad/s)")};
        records.push_back(std::move(r));
    }

    if (!have_header)
        fail(path, 0, "",
             fmt::format("the particle file is empty; expected a header row ({}) and one row per particle",
                         column_list(0, kRequiredColumns)));
    if (records.empty()) fail(path, 0, "", "the particle file holds a header row but no particles");
    return records;
}

}  // namespace sdem
