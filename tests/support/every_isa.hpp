// Tests parametrised over the kernels' instruction sets (src/sinterdem/simd/README.md): each runs
// with its set in use, and is skipped where the processor lacks it.
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <ostream>
#include <string>

#include "sinterdem/simd/isa.hpp"

namespace sdem::simd {
// The set's name in test listings (GetParam() = avx2), not its bytes.
inline void PrintTo(Isa isa, std::ostream* os) {
    *os << isa_name(isa);
}
}  // namespace sdem::simd

class EveryIsa : public ::testing::TestWithParam<sdem::simd::Isa> {
  protected:
    void SetUp() override {
        if (GetParam() > sdem::simd::cpu_isa())
            GTEST_SKIP() << "this processor lacks " << sdem::simd::isa_name(GetParam());
        isa_.emplace(GetParam());
    }
    void TearDown() override { isa_.reset(); }

  private:
    std::optional<sdem::simd::ScopedIsa> isa_;
};

inline std::string isa_test_name(const ::testing::TestParamInfo<sdem::simd::Isa>& info) {
    return std::string(sdem::simd::isa_name(info.param));
}
