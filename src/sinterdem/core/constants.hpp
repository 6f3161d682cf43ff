// Physical constants (CODATA 2018, exact SI values where defined).
#pragma once

namespace sdem {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kBoltzmann = 1.380649e-23;   // J/K
inline constexpr double kGasConstant = 8.314462618;  // J/(mol K)

}  // namespace sdem
