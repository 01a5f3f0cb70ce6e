// Configs shared by the libsim test suites.
#pragma once

namespace lfo::sim::test {

/// The paper's column (l_x = l_y = 5, F = 12, A = 1, S = 400), ten periods, no transient; tests
/// override what they need with --set style strings.
inline constexpr const char* kColumnToml = R"(
[box]
lx = 5.0
ly = 5.0
[particles]
filling = 12.0
[drive]
amplitude = 1.0
strength = 400.0
[run]
periods = 10.0
)";

}  // namespace lfo::sim::test
