// The kernels' instruction sets (simd/isa.hpp) and the run-time choice among a kernel's builds
// (simd/dispatch.hpp): names, the processor's sets, pick() taking the set in use and falling back
// past missing variants, and SINTERDEM_ISA on the command line.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "sinterdem/simd/dispatch.hpp"
#include "sinterdem/simd/isa.hpp"
#include "support/command.hpp"
#include "support/every_isa.hpp"

namespace {

using sdem::simd::Isa;

int base_kernel() {
    return 0;
}
int avx2_kernel() {
    return 1;
}
int avx512_kernel() {
    return 2;
}

TEST(Isa, NamesReadBack) {
    for (const Isa isa : sdem::simd::kIsas) EXPECT_EQ(sdem::simd::parse_isa(sdem::simd::isa_name(isa)), isa);
    EXPECT_FALSE(sdem::simd::parse_isa("avx"));
    EXPECT_FALSE(sdem::simd::parse_isa("AVX2"));
    EXPECT_FALSE(sdem::simd::parse_isa(""));
}

TEST(Isa, TheSupportedSetsRunFromBaseToTheProcessors) {
    const auto sets = sdem::simd::supported_isas();
    ASSERT_FALSE(sets.empty());
    EXPECT_EQ(sets.front(), Isa::base);
    EXPECT_EQ(sets.back(), sdem::simd::cpu_isa());
    EXPECT_EQ(sets.size(), static_cast<std::size_t>(sdem::simd::cpu_isa()) + 1);
}

TEST(Isa, NoSetAboveTheProcessorsCanBeUsed) {
    if (sdem::simd::cpu_isa() == Isa::avx512) GTEST_SKIP() << "this processor runs every set";
    const Isa before = sdem::simd::active_isa();
    EXPECT_THROW(sdem::simd::use_isa(Isa::avx512), std::invalid_argument);
    EXPECT_EQ(sdem::simd::active_isa(), before);
}

// pick() returns the variant of the set in use, or the next narrower one that the build has.
using PickOnEveryIsa = EveryIsa;
TEST_P(PickOnEveryIsa, TakesTheVariantOfTheSetInUse) {
    const int isa = static_cast<int>(GetParam());
    EXPECT_EQ(sdem::simd::active_isa(), GetParam());
    EXPECT_EQ(sdem::simd::pick(base_kernel, avx2_kernel, avx512_kernel)(), isa);
    EXPECT_EQ(sdem::simd::pick(base_kernel, nullptr, avx512_kernel)(), isa == 2 ? 2 : 0);
    EXPECT_EQ(sdem::simd::pick(base_kernel, avx2_kernel, nullptr)(), isa >= 1 ? 1 : 0);
    EXPECT_EQ(sdem::simd::pick(base_kernel, nullptr, nullptr)(), 0);
    {
        const sdem::simd::ScopedIsa lower(Isa::base);
        EXPECT_EQ(sdem::simd::pick(base_kernel, avx2_kernel, avx512_kernel)(), 0);
    }
    EXPECT_EQ(sdem::simd::pick(base_kernel, avx2_kernel, avx512_kernel)(), isa);
}
INSTANTIATE_TEST_SUITE_P(Isa, PickOnEveryIsa, ::testing::ValuesIn(sdem::simd::kIsas), isa_test_name);

// SINTERDEM_ISA chooses the set of a run; --version names it, and the processor's sets.
TEST(Isa, TheEnvironmentChoosesTheSetOfARun) {
    for (const Isa isa : sdem::simd::supported_isas()) {
        const cmd::Result r =
            cmd::sinterdem("--version", "SINTERDEM_ISA=" + std::string(sdem::simd::isa_name(isa)));
        EXPECT_EQ(r.code, 0);
        EXPECT_NE(r.output.find("(in use: " + std::string(sdem::simd::isa_name(isa)) + ")"),
                  std::string::npos)
            << r.output;
    }
    const cmd::Result bad = cmd::sinterdem("--version", "SINTERDEM_ISA=avx3");
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.output.find("SINTERDEM_ISA=avx3"), std::string::npos) << bad.output;
}

}  // namespace
