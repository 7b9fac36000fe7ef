// Walks hrp2like four steps forward with the online API and prints one line per landing.
// usage: walk MODELS_DIR   (the folder holding hrp2like/hrp2like.urdf)
#include <cmath>
#include <cstdio>
#include <string>

#include "legmotion/pattern_generator.hpp"

int main(int argc, char** argv) {
  using namespace legmotion;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODELS_DIR\n", argv[0]);
    return 2;
  }
  RobotConfig robot;
  robot.name = "hrp2like";
  robot.urdf_path = std::string(argv[1]) + "/hrp2like/hrp2like.urdf";
  robot.root_link = "WAIST_LINK";
  const char* parts[6] = {"HIP_Y", "HIP_R", "HIP_P", "KNEE", "ANKLE_P", "ANKLE_R"};
  for (const char* p : parts) {
    robot.leg_joints[index(Side::Left)].push_back(std::string("LLEG_") + p);
    robot.leg_joints[index(Side::Right)].push_back(std::string("RLEG_") + p);
  }
  robot.sole_frames[index(Side::Left)] = "l_sole";
  robot.sole_frames[index(Side::Right)] = "r_sole";
  robot.sole_polygon = {{0.14, 0.069}, {-0.077, 0.069}, {-0.077, -0.069}, {0.14, -0.069}};
  robot.collision_spheres = {{"r_foot", "RLEG_LINK5", {0.0, 0.0, -0.045}, 0.065},
                             {"l_foot", "LLEG_LINK5", {0.0, 0.0, -0.045}, 0.065}};
  robot.collision_pairs = {{"l_foot", "r_foot"}};
  const double deg = M_PI / 180.0, leg[6] = {0, 0, -26 * deg, 50 * deg, -24 * deg, 0};
  robot.half_sitting.resize(12);
  for (int k = 0; k < 6; ++k) robot.half_sitting[k] = robot.half_sitting[6 + k] = leg[k];

  try {
    PatternGenerator gen(robot, GeneratorSettings{}, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0});
    for (int i = 0; i < 4; ++i) {
      Footstep f;
      f.side = i % 2 == 0 ? Side::Right : Side::Left;
      f.pose = Pose2{0.15 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
      gen.add_footstep(f);
    }
    int landed = 0;
    while (!gen.finished()) {
      const CycleOutput& out = gen.step();
      if (gen.steps_completed() > landed) {
        landed = gen.steps_completed();
        std::printf("t=%.3f landed step %d, min distance %.4f m\n", out.t, landed - 1, out.min_distance);
      }
    }
    if (!gen.failure().empty()) {
      std::fprintf(stderr, "walk failed: %s\n", gen.failure().c_str());
      return 1;
    }
    std::printf("walk completed: %d steps\n", gen.steps_completed());
  } catch (const InvalidArgument& e) {
    std::fprintf(stderr, "refused: %s\n", e.what());
    return 2;
  }
  return 0;
}
