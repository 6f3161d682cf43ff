// libFuzzer target: the case reader (io/case_reader.hpp) on arbitrary bytes. The input is the
// case text, optionally followed by NUL-separated --set overrides ("KEY=VALUE"). Bad input may
// only throw InputError; any other exception, crash, sanitizer report or hang is a bug.
// Particle files named by the case are looked up in SINTERDEM_FUZZ_FILES (default: fuzz/files).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sinterdem/core/error.hpp"
#include "sinterdem/io/case_reader.hpp"

namespace {

std::string files_dir() {
    const char* d = std::getenv("SINTERDEM_FUZZ_FILES");
    return d && *d ? d : SINTERDEM_FUZZ_FILES;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string dir = files_dir();
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    const std::size_t end = all.find('\0');
    const std::string_view text = all.substr(0, end);
    std::vector<std::string> overrides;
    for (std::size_t pos = end; pos != std::string_view::npos && pos < all.size();) {
        const std::size_t next = all.find('\0', pos + 1);
        overrides.emplace_back(all.substr(pos + 1, next == std::string_view::npos ? next : next - pos - 1));
        pos = next;
    }
    try {
        (void)sdem::parse_case(text, dir + "/case.toml", dir, overrides);
    } catch (const sdem::InputError&) {
    }
    return 0;
}
