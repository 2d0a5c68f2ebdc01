// Robot YAML loader (load_robot).
#include "capbench/worlds/robot.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const capbench::fuzz::Scratch scratch("robot", {});
  const std::string path = scratch.write("robot.yaml", data, size);
  return capbench::fuzz::expect_input_error([&] {
    const capbench::RobotSpec r = capbench::load_robot(path);
    // Validation promises a robot that can tip: both angles finite and in (0, pi/2).
    const double a = r.roll_tip_angle(), b = r.pitch_tip_angle();
    if (!(a > 0 && a < M_PI / 2 && b > 0 && b < M_PI / 2)) capbench::fuzz::invariant_failed("tip angles out of range");
  });
}
