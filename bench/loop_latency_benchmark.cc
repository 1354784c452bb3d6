// The servo loop's latency: from a camera image's arrival in servo::ServoNode's handler to the
// publication of its velocity command (ServoIteration::processing_s), at 640x480 with AprilTag
// detection, on memq:// in one thread; where that time goes; what the simulated camera
// (sim::TargetCamera) takes to render an image; and the estimator's accuracy on the same images.
//
// What is measured, in order:
//  - render: TargetCamera::Render at the chosen size and rays per pixel, with the chosen noise and
//    without, wall and thread CPU time per image.
//  - loop: the images of a trajectory (rendered once, before timing, with the noise) are
//    published on memq:// as eyeloop_msgs::camera_image_t, each after a fresh robot state, to a
//    ServoNode with eyeloop servo's defaults (tag 0.08 m, id 0, quad_decimate 2, PBVS; the
//    estimator's other defaults, one detector thread). processing: the node's own figure, wall
//    clock, image received in the handler to command published. handle: the handleTimeout call
//    that dispatches the image (LCM's decode of the 307 kB message plus the handler), wall and
//    thread CPU time. CPU time is the robust figure on a shared machine, where wall time also
//    counts other processes' share of the core.
//  - breakdown: the stages of the handler timed one by one on the same images (thread CPU
//    time): the message's copy into a vision::GrayImage (messages::DecodeCameraImage, as the node
//    decodes it), the copy into a vpImage (as the estimator does it), ViSP's detector alone
//    (vpDetectorAprilTag::detect) without and with the estimator's quad_sigma, ViSP's getPose
//    after it with the estimator's pose methods before (HOMOGRAPHY_VIRTUAL_VS) and now
//    (HOMOGRAPHY), one vpPose VIRTUAL_VS on the four corners (the estimator runs one for each
//    of the two candidate poses), vision::AprilTagEstimator::Estimate without and with the
//    corner refinement (the difference is the refinement), the intrinsics' check against the
//    image (vision::ValidateIntrinsicsForImage: pinhole, and a k1 = -0.3 lens whose model states
//    its image size or not), and the control law: TagTracker::Choose plus VisualServo::Update.
//  - accuracy: the estimator's pose and corner errors against the rendered poses, with the
//    servo's options and with quad_sigma 0.
//  - detection: ViSP's detector alone on tags 0.4-2.5 m away (120-19 px wide) with quad_sigma 0,
//    0.8 and 1.0: how often it finds the tag, and how long it takes.
//  - boards: the loop again (ServoNode on memq://, eyeloop servo --target-file's path: the
//    board's estimator in place of the tag's, PBVS), on --board_images images of each of three
//    boards rendered (tests/vision/synthetic_camera.h's plane renderer, 2x2 rays per pixel, noise
//    2 grey levels) along the same trajectory, the board's centre where the tag's is: a 7x5
//    ChArUco board (3 cm squares, 2.2 cm 5X5 markers, 24 inner corners), a 9x6 chessboard
//    (3 cm, 54 corners), a 5x4 ArUco grid (4 cm 4X4 markers, 1 cm apart, 80 corners).
//
// The trajectory passes through the demo mission's three goals (the tag 0.40-0.65 m away, 75-120
// px wide, tilted up to 22 degrees), so every image shows the tag; the node's goal is off the
// trajectory, so it servos on every image and never converges.
//
// Run on one core, with other work kept off it if possible:
//   taskset -c 1 build/bin/bench_loop_latency --images=300 --repetitions=3 --json=loop.json
// Flags: --images=N (300), --repetitions=R (3: the images are sent R times, times pooled),
// --render_images=N (20), --detection_images=N (20 per distance; 0 skips that part),
// --quad_decimate=F (2), --quad_sigma=F (AprilTagOptions' default), --samples_per_pixel=N (16),
// --noise=GREY_LEVELS (2), --board_images=N (60 per board; 0 skips them), --json=PATH (also write
// the figures as JSON). Exit status 1 when an
// image of the loop (the tag's or a board's) was not detected or not answered, 2 on a bad flag.
// Percentiles are of the pooled samples, nearest rank below: sorted[floor(p (n - 1))].
#include "core/units.h"
#include "messages/channels.h"
#include "messages/image_message.h"
#include "servo/servo_node.h"
#include "servo/tag_tracker.h"
#include "servo/visual_servo.h"
#include "sim/target_camera.h"
#include "vision/apriltag_estimator.h"
#include "vision/aruco_grid_estimator.h"
#include "vision/aruco_textures.h"
#include "vision/camera_intrinsics.h"
#include "vision/charuco_estimator.h"
#include "vision/chessboard_estimator.h"
#include "vision/gray_image.h"
#include "vision/synthetic_camera.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/core/vpPoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>
#include <visp3/vision/vpPose.h>
#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace eyeloop;

constexpr std::int64_t kStartUtime = 1'000'000'000;
constexpr std::int64_t kImagePeriodUs = 33'333;  // 30 images/s

struct Flags {
  int images = 300;
  int repetitions = 3;
  int render_images = 20;
  int detection_images = 20;
  float quad_decimate = 2.0f;
  std::optional<float> quad_sigma;  // unset: AprilTagOptions' default
  int samples_per_pixel = 16;
  double noise = 2.0;
  int board_images = 60;
  std::string json;
};

[[noreturn]] void Usage(const std::string& problem) {
  std::fprintf(stderr,
               "bench_loop_latency: %s\nflags: --images=N --repetitions=R --render_images=N "
               "--detection_images=N "
               "--quad_decimate=F --quad_sigma=F --samples_per_pixel=N --noise=GREY_LEVELS "
               "--board_images=N --json=PATH\n",
               problem.c_str());
  std::exit(2);
}

Flags ParseFlags(int argc, char** argv) {
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    const size_t equals = argument.find('=');
    if (argument.rfind("--", 0) != 0 || equals == std::string::npos) Usage("bad flag " + argument);
    const std::string name = argument.substr(2, equals - 2);
    const std::string value = argument.substr(equals + 1);
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    const bool numeric = !value.empty() && *end == '\0' && std::isfinite(number);
    if (name == "json") {
      flags.json = value;
      continue;
    }
    if (!numeric) Usage("--" + name + " needs a number, got '" + value + "'");
    if (name == "images" && number >= 1) {
      flags.images = static_cast<int>(number);
    } else if (name == "repetitions" && number >= 1) {
      flags.repetitions = static_cast<int>(number);
    } else if (name == "render_images" && number >= 1) {
      flags.render_images = static_cast<int>(number);
    } else if (name == "detection_images" && number >= 0) {
      flags.detection_images = static_cast<int>(number);
    } else if (name == "quad_decimate" && number >= 1) {
      flags.quad_decimate = static_cast<float>(number);
    } else if (name == "quad_sigma" && number >= 0) {
      flags.quad_sigma = static_cast<float>(number);
    } else if (name == "samples_per_pixel" && number >= 1 && number <= 256) {
      flags.samples_per_pixel = static_cast<int>(number);
    } else if (name == "noise" && number >= 0) {
      flags.noise = number;
    } else if (name == "board_images" && number >= 0) {
      flags.board_images = static_cast<int>(number);
    } else {
      Usage("unknown flag or value out of range: " + argument);
    }
  }
  return flags;
}

double ThreadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Median, p99, mean, min, max of a sample, times `scale` (1e3: seconds to milliseconds).
struct Summary {
  double median = 0.0, p99 = 0.0, mean = 0.0, min = 0.0, max = 0.0;
  long count = 0;
};

Summary Summarize(std::vector<double> values, double scale = 1e3) {
  Summary summary;
  if (values.empty()) return summary;
  std::sort(values.begin(), values.end());
  const auto at = [&](double fraction) {
    return scale * values[static_cast<size_t>(std::floor(fraction * (values.size() - 1)))];
  };
  summary.median = at(0.5);
  summary.p99 = at(0.99);
  double sum = 0.0;
  for (double value : values) sum += value;
  summary.mean = scale * sum / static_cast<double>(values.size());
  summary.min = scale * values.front();
  summary.max = scale * values.back();
  summary.count = static_cast<long>(values.size());
  return summary;
}

nlohmann::ordered_json ToJson(const Summary& summary, const std::string& unit = "ms") {
  return {{"median_" + unit, summary.median}, {"p99_" + unit, summary.p99},
          {"mean_" + unit, summary.mean},     {"min_" + unit, summary.min},
          {"max_" + unit, summary.max},       {"count", summary.count}};
}

using Rows = std::vector<std::pair<std::string, Summary>>;

void PrintRow(const std::string& what, const Summary& summary) {
  std::printf("  %-58s %8.3f %8.3f %8.3f %8.3f\n", what.c_str(), summary.median, summary.p99,
              summary.mean, summary.max);
}

void PrintHeader(const std::string& title, const std::string& unit = "milliseconds") {
  std::printf("%s\n  %-58s %8s %8s %8s %8s\n", title.c_str(), ("(" + unit + ")").c_str(), "median",
              "p99", "mean", "max");
}

// The tag at (x, y, z) in the camera frame, facing the camera, then turned by tilt_x, tilt_y
// about its own axes and spin about its normal (degrees): as the demo mission's goals.
Eigen::Isometry3d FacingPose(double x, double y, double z, double tilt_x_deg, double tilt_y_deg,
                             double spin_deg) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() *
                 Eigen::AngleAxisd(spin_deg * kDegree, Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(tilt_x_deg * kDegree, Eigen::Vector3d::UnitX()) *
                 Eigen::AngleAxisd(tilt_y_deg * kDegree, Eigen::Vector3d::UnitY());
  cMo.translation() = Eigen::Vector3d(x, y, z);
  return cMo;
}

// `count` poses cMo along straight segments (translation linear, rotation slerped) from a far,
// tilted start through the demo mission's goals.
std::vector<Eigen::Isometry3d> Trajectory(int count) {
  const std::vector<Eigen::Isometry3d> waypoints = {
      FacingPose(0.05, -0.03, 0.65, 20.0, -10.0, 30.0),  // start: far, tilted
      FacingPose(0.02, -0.015, 0.40, 12.0, 0.0, 10.0),   // "closer, tilted"
      FacingPose(-0.04, 0.03, 0.55, 0.0, -10.0, -25.0),  // "off-centre, turned"
      FacingPose(0.0, 0.0, 0.5, 0.0, 0.0, 0.0),          // "nominal view"
  };
  std::vector<Eigen::Isometry3d> poses;
  const int segments = static_cast<int>(waypoints.size()) - 1;
  for (int k = 0; k < count; ++k) {
    const double s = count == 1 ? 0.0 : static_cast<double>(k) * segments / (count - 1);
    const int segment = std::min(static_cast<int>(s), segments - 1);
    const double t = s - segment;
    const Eigen::Isometry3d& a = waypoints[segment];
    const Eigen::Isometry3d& b = waypoints[segment + 1];
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    cMo.linear() =
        Eigen::Quaterniond(a.linear()).slerp(t, Eigen::Quaterniond(b.linear())).toRotationMatrix();
    cMo.translation() = (1.0 - t) * a.translation() + t * b.translation();
    poses.push_back(cMo);
  }
  return poses;
}

sim::TargetCameraOptions CameraOptions(const Flags& flags) {
  sim::TargetCameraOptions options;  // 640x480, px = py = 600, tag 0.08 m, id 0
  options.samples_per_pixel = flags.samples_per_pixel;
  options.noise_grey_levels = flags.noise;
  return options;
}

vision::CameraIntrinsics Intrinsics(const sim::TargetCameraOptions& camera) {
  return vision::MakeIntrinsicsWithoutDistortion(camera.px, camera.py, camera.u0, camera.v0);
}

eyeloop_msgs::camera_image_t ToMessage(const vision::GrayImage& image) {
  eyeloop_msgs::camera_image_t message;
  message.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  message.session_id = "camera-1";
  message.width = image.width;
  message.height = image.height;
  message.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  message.row_stride = image.width;
  message.size = static_cast<std::int32_t>(image.pixels.size());
  message.data = image.pixels;
  return message;
}

eyeloop_msgs::robot_state_t RobotState(std::int64_t utime, std::int64_t seq) {
  eyeloop_msgs::robot_state_t state;
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = utime;
  state.seq = seq;
  state.session_id = "robot-1";
  state.num_joints = 0;
  state.fMe_translation[0] = 0.5;
  state.fMe_translation[1] = 0.0;
  state.fMe_translation[2] = 0.6;
  state.fMe_quaternion_wxyz[0] = 0.0;
  state.fMe_quaternion_wxyz[1] = 1.0;
  state.fMe_quaternion_wxyz[2] = 0.0;
  state.fMe_quaternion_wxyz[3] = 0.0;
  return state;
}

servo::ServoNodeOptions NodeOptions(const sim::TargetCameraOptions& camera, const Flags& flags) {
  servo::ServoNodeOptions options;
  options.intrinsics = Intrinsics(camera);
  options.tag.quad_decimate = flags.quad_decimate;  // eyeloop servo's --quad-decimate default
  if (flags.quad_sigma) options.tag.quad_sigma = *flags.quad_sigma;
  options.servo.law.smooth_start_s = 0.2;  // eyeloop servo's default
  options.mission = {servo::Goal{"off the trajectory", FacingPose(0.0, 0.01, 0.45, 5, 5, 0)}};
  options.session_id = "bench";
  return options;
}

// Rendering with the chosen noise and without, wall and thread CPU time.
Rows MeasureRender(const Flags& flags, const std::vector<Eigen::Isometry3d>& poses) {
  Rows rows;
  for (const bool noisy : {true, false}) {
    sim::TargetCameraOptions options = CameraOptions(flags);
    if (!noisy) options.noise_grey_levels = 0.0;
    sim::TargetCamera camera(options);
    camera.Render(poses.front());  // the noise table is built on the first noisy image
    std::vector<double> wall, cpu;
    for (int k = 0; k < flags.render_images; ++k) {
      const Eigen::Isometry3d& cMo =
          poses[static_cast<size_t>(k) * poses.size() / static_cast<size_t>(flags.render_images)];
      const double wall_start = WallSeconds();
      const double cpu_start = ThreadCpuSeconds();
      const vision::GrayImage image = camera.Render(cMo);
      cpu.push_back(ThreadCpuSeconds() - cpu_start);
      wall.push_back(WallSeconds() - wall_start);
      if (image.pixels.empty()) std::abort();
    }
    char name[96];
    std::snprintf(name, sizeof(name), "%d rays per pixel, noise %.1f grey levels",
                  options.samples_per_pixel, options.noise_grey_levels);
    rows.emplace_back(std::string(name) + ", wall", Summarize(wall));
    rows.emplace_back(std::string(name) + ", thread CPU", Summarize(cpu));
  }
  return rows;
}

struct CommandCounter {
  void Handle(const lcm::ReceiveBuffer*, const std::string&,
              const eyeloop_msgs::velocity_command_t*) {
    ++commands;
  }
  long commands = 0;
};

struct LoopFigures {
  Summary processing, handle_wall, handle_cpu;
  long images = 0, detected = 0, commands = 0;
};

LoopFigures MeasureLoop(const Flags& flags, const servo::ServoNodeOptions& options,
                        const std::vector<eyeloop_msgs::camera_image_t>& images) {
  lcm::LCM lcm("memq://");
  if (!lcm.good()) Usage("cannot open memq://");
  servo::ServoNode node(lcm, options);
  LoopFigures figures;
  std::vector<double> processing, handle_wall, handle_cpu;
  node.OnIteration([&](const servo::ServoIteration& iteration) {
    processing.push_back(iteration.processing_s);
    if (iteration.detected) ++figures.detected;
  });
  CommandCounter counter;
  lcm.subscribe(messages::kVelocityCommandChannel, &CommandCounter::Handle, &counter);

  // The node follows a robot session from its robot_session_takeover_states-th state in a row
  // (servo/servo_node.h): that many states before the first image, 1 ms apart.
  std::int64_t seq = 0, robot_seq = 0;
  // Likewise a camera session from its camera_session_takeover_images-th image: the images
  // before it are refused unseen, and not counted.
  for (int k = options.robot_session_takeover_states; k > 0; --k) {
    const eyeloop_msgs::robot_state_t state = RobotState(kStartUtime - 1000 * k, ++robot_seq);
    lcm.publish(messages::kRobotStateChannel, &state);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  for (int k = 1; k < options.camera_session_takeover_images; ++k) {
    eyeloop_msgs::camera_image_t image = images.front();
    image.utime = kStartUtime + (++seq) * kImagePeriodUs;
    image.seq = seq;
    const eyeloop_msgs::robot_state_t state = RobotState(image.utime, ++robot_seq);
    lcm.publish(messages::kRobotStateChannel, &state);
    lcm.publish(messages::kCameraImageChannel, &image);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  for (int repetition = 0; repetition < flags.repetitions; ++repetition) {
    for (const eyeloop_msgs::camera_image_t& prototype : images) {
      ++seq;
      const std::int64_t utime = kStartUtime + seq * kImagePeriodUs;
      const eyeloop_msgs::robot_state_t state = RobotState(utime, ++robot_seq);
      lcm.publish(messages::kRobotStateChannel, &state);
      while (lcm.handleTimeout(0) > 0) {
      }
      eyeloop_msgs::camera_image_t image = prototype;
      image.utime = utime;
      image.seq = seq;
      lcm.publish(messages::kCameraImageChannel, &image);
      // memq:// dispatches one message per call: this one is the image.
      const double wall_start = WallSeconds();
      const double cpu_start = ThreadCpuSeconds();
      lcm.handleTimeout(0);
      handle_cpu.push_back(ThreadCpuSeconds() - cpu_start);
      handle_wall.push_back(WallSeconds() - wall_start);
      while (lcm.handleTimeout(0) > 0) {
      }
      ++figures.images;
    }
  }
  figures.commands = counter.commands;
  figures.processing = Summarize(processing);
  figures.handle_wall = Summarize(handle_wall);
  figures.handle_cpu = Summarize(handle_cpu);
  return figures;
}

// Times `stage` on every image (thread CPU time) and summarizes.
Summary TimeStage(size_t count, const std::function<void(size_t)>& stage) {
  std::vector<double> seconds;
  for (size_t k = 0; k < count; ++k) {
    const double start = ThreadCpuSeconds();
    stage(k);
    seconds.push_back(ThreadCpuSeconds() - start);
  }
  return Summarize(seconds);
}

// The estimator's detector settings (vision/apriltag_estimator.cc), with `quad_sigma`.
void Configure(vpDetectorAprilTag& detector, const vision::AprilTagOptions& tag, float quad_sigma) {
  detector.setAprilTagQuadDecimate(tag.quad_decimate);
  detector.setAprilTagQuadSigma(quad_sigma);
  detector.setAprilTagNbThreads(1);
  detector.setZAlignedWithCameraAxis(false);
}

Rows MeasureBreakdown(const Flags& flags, const sim::TargetCameraOptions& camera,
                      const std::vector<eyeloop_msgs::camera_image_t>& messages) {
  const vision::CameraIntrinsics intrinsics = Intrinsics(camera);
  const servo::ServoNodeOptions node_options = NodeOptions(camera, flags);
  const vision::AprilTagOptions& tag = node_options.tag;
  const size_t count = messages.size();
  Rows rows;

  // Each stage writes into buffers kept from one image to the next, as the node and the
  // estimator do (fresh 307 kB buffers would add the kernel's first-touch page faults).
  rows.emplace_back("message -> GrayImage (messages::DecodeCameraImage)",
                    TimeStage(count, [&](size_t k) {
                      const vision::GrayImage image = messages::DecodeCameraImage(messages[k]);
                      if (image.pixels.empty()) std::abort();
                    }));
  std::vector<vision::GrayImage> images;
  for (const eyeloop_msgs::camera_image_t& message : messages)
    images.push_back(messages::DecodeCameraImage(message));
  vpImage<unsigned char> visp_image(static_cast<unsigned>(camera.height),
                                    static_cast<unsigned>(camera.width));
  const auto copy = [&](size_t k) {
    std::copy(images[k].pixels.begin(), images[k].pixels.end(), visp_image.bitmap);
  };
  rows.emplace_back("GrayImage -> vpImage copy (Estimate's)", TimeStage(count, copy));

  // ViSP's detector alone, without and with the estimator's blur; the detector's input is
  // copied afresh (untimed) before each detection, since AprilTag may blur it in place.
  const auto detect_row = [&](float quad_sigma) {
    vpDetectorAprilTag detector(vpDetectorAprilTag::TAG_36h11, vpDetectorAprilTag::HOMOGRAPHY);
    Configure(detector, tag, quad_sigma);
    std::vector<double> seconds;
    for (size_t k = 0; k < count; ++k) {
      copy(k);
      const double start = ThreadCpuSeconds();
      detector.detect(visp_image);
      seconds.push_back(ThreadCpuSeconds() - start);
    }
    char name[96];
    std::snprintf(name, sizeof(name), "ViSP detect alone, quad_sigma %.1f%s", quad_sigma,
                  quad_sigma == tag.quad_sigma ? " (estimator's)" : "");
    rows.emplace_back(name, Summarize(seconds));
  };
  detect_row(0.0f);
  if (tag.quad_sigma != 0.0f) detect_row(tag.quad_sigma);

  // ViSP's getPose after a detection, with the pose methods of the estimator before (HOMOGRAPHY_
  // VIRTUAL_VS) and now (HOMOGRAPHY), both with AprilTag's second solution; and one
  // vpPose::VIRTUAL_VS on the four corners, of which the estimator runs one per candidate.
  vpCameraParameters visp_camera;
  visp_camera.initPersProjWithoutDistortion(intrinsics.px, intrinsics.py, intrinsics.u0,
                                            intrinsics.v0);
  for (const auto method :
       {vpDetectorAprilTag::HOMOGRAPHY_VIRTUAL_VS, vpDetectorAprilTag::HOMOGRAPHY}) {
    vpDetectorAprilTag detector(vpDetectorAprilTag::TAG_36h11, method);
    Configure(detector, tag, tag.quad_sigma);
    std::vector<double> pose_seconds, vvs_seconds;
    for (size_t k = 0; k < count; ++k) {
      copy(k);
      if (!detector.detect(visp_image) || detector.getNbObjects() != 1) continue;
      vpHomogeneousMatrix cMo, cMo_second;
      double start = ThreadCpuSeconds();
      detector.getPose(0, tag.tag_size_m, visp_camera, cMo, &cMo_second);
      pose_seconds.push_back(ThreadCpuSeconds() - start);
      if (method != vpDetectorAprilTag::HOMOGRAPHY) continue;
      const double half = tag.tag_size_m / 2.0;
      const double model[4][2] = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
      const std::vector<vpImagePoint> corners = detector.getTagsCorners().at(0);
      start = ThreadCpuSeconds();
      std::vector<vpPoint> points;
      for (size_t c = 0; c < 4; ++c) {
        double x = 0.0, y = 0.0;
        vpPixelMeterConversion::convertPoint(visp_camera, corners[c], x, y);
        vpPoint point;
        point.setWorldCoordinates(model[c][0], model[c][1], 0.0);
        point.set_x(x);
        point.set_y(y);
        points.push_back(point);
      }
      vpPose pose;
      pose.addPoints(points);
      pose.computePose(vpPose::VIRTUAL_VS, cMo);
      vvs_seconds.push_back(ThreadCpuSeconds() - start);
    }
    if (method == vpDetectorAprilTag::HOMOGRAPHY) {
      rows.emplace_back("ViSP getPose HOMOGRAPHY + second pose (now)", Summarize(pose_seconds));
      rows.emplace_back("vpPose VIRTUAL_VS on 4 corners, one candidate", Summarize(vvs_seconds));
    } else {
      rows.emplace_back("ViSP getPose HOMOGRAPHY_VIRTUAL_VS + second (before)",
                        Summarize(pose_seconds));
    }
  }

  for (const bool refine : {false, true}) {
    vision::AprilTagOptions options = tag;
    options.refine_corners = refine;
    vision::AprilTagEstimator estimator(options);
    rows.emplace_back(refine ? "AprilTagEstimator::Estimate (servo's options)"
                             : "AprilTagEstimator::Estimate, refine_corners = false",
                      TimeStage(count, [&](size_t k) {
                        if (!estimator.Estimate(images[k], intrinsics).detected) std::abort();
                      }));
  }

  // The check every estimator makes of the intrinsics against each image: for a lens whose
  // model states no image size it inverts the model over a 17 x 17 grid of the image.
  vision::CameraIntrinsics lens = intrinsics;
  lens.distortion.model = vision::DistortionModel::kRadialTangential;
  lens.distortion.coefficients = {-0.3, 0.08, 0.001, -0.0005, 0.0};
  vision::CameraIntrinsics sized_lens = lens;
  sized_lens.image_width = static_cast<unsigned>(camera.width);
  sized_lens.image_height = static_cast<unsigned>(camera.height);
  for (const auto& [name, model] :
       {std::pair{"ValidateIntrinsicsForImage, pinhole", intrinsics},
        std::pair{"ValidateIntrinsicsForImage, k1 -0.3 lens stating its size", sized_lens},
        std::pair{"ValidateIntrinsicsForImage, k1 -0.3 lens stating no size", lens}}) {
    rows.emplace_back(name, TimeStage(count, [&, &model = model](size_t k) {
                        vision::ValidateIntrinsicsForImage(model, images[k].width, images[k].height,
                                                           images[k].name);
                      }));
  }

  vision::AprilTagEstimator estimator(tag);
  std::vector<vision::TargetObservation> observations;
  for (const vision::GrayImage& image : images) {
    observations.push_back(estimator.Estimate(image, intrinsics));
  }
  servo::VisualServo visual_servo(node_options.servo, intrinsics, node_options.eMc);
  visual_servo.SetGoal(node_options.mission.front().cdMo);
  servo::TagTracker tracker(node_options.tracker);
  rows.emplace_back(
      "control: TagTracker::Choose + VisualServo::Update", TimeStage(count, [&](size_t k) {
        const std::int64_t utime = kStartUtime + static_cast<std::int64_t>(k + 1) * kImagePeriodUs;
        const servo::TrackedTag chosen = tracker.Choose(observations[k], utime);
        const servo::TagMeasurement measurement{chosen.cMo, observations[k].image_points_px,
                                                observations[k].model_points_o};
        const servo::ServoStep step =
            visual_servo.Update(measurement, 1e-6 * static_cast<double>(utime));
        if (!step.end_effector_twist.allFinite()) std::abort();
      }));
  return rows;
}

// The estimator's errors against the poses the images were rendered at, with the servo's
// options and with quad_sigma 0: rotation (degrees), translation (mm), corners (RMS px).
struct AccuracyFigures {
  std::string name;
  Summary rotation_deg, translation_mm, corner_px;
  long detected = 0;
};

std::vector<AccuracyFigures> MeasureAccuracy(
    const Flags& flags, const sim::TargetCameraOptions& camera,
    const std::vector<eyeloop_msgs::camera_image_t>& messages,
    const std::vector<Eigen::Isometry3d>& poses) {
  const vision::CameraIntrinsics intrinsics = Intrinsics(camera);
  const vision::AprilTagOptions servo_tag = NodeOptions(camera, flags).tag;
  std::vector<float> sigmas = {servo_tag.quad_sigma};
  if (servo_tag.quad_sigma != 0.0f) sigmas.push_back(0.0f);
  std::vector<AccuracyFigures> figures;
  for (const float quad_sigma : sigmas) {
    vision::AprilTagOptions tag = servo_tag;
    tag.quad_sigma = quad_sigma;
    vision::AprilTagEstimator estimator(tag);
    std::vector<double> rotation_rad, translation_m, corner_px;
    AccuracyFigures row;
    for (size_t k = 0; k < messages.size(); ++k) {
      const vision::TargetObservation observation =
          estimator.Estimate(messages::DecodeCameraImage(messages[k]), intrinsics);
      if (!observation.detected) continue;
      ++row.detected;
      const Eigen::Isometry3d& cMo = poses[k];
      rotation_rad.push_back(
          Eigen::AngleAxisd(observation.cMo.linear() * cMo.linear().transpose()).angle());
      translation_m.push_back((observation.cMo.translation() - cMo.translation()).norm());
      double sum_squared = 0.0;
      for (size_t c = 0; c < observation.image_points_px.size(); ++c) {
        sum_squared += (observation.image_points_px[c] -
                        vision::ProjectToPixel(intrinsics, cMo * observation.model_points_o[c]))
                           .squaredNorm();
      }
      corner_px.push_back(std::sqrt(sum_squared / observation.image_points_px.size()));
    }
    char name[64];
    std::snprintf(name, sizeof(name), "quad_sigma %.1f%s", quad_sigma,
                  quad_sigma == servo_tag.quad_sigma ? " (servo's options)" : "");
    row.name = name;
    row.rotation_deg = Summarize(rotation_rad, 1.0 / kDegree);
    row.translation_mm = Summarize(translation_m, 1e3);
    row.corner_px = Summarize(corner_px, 1.0);
    figures.push_back(row);
  }
  return figures;
}

// ViSP's detector on tags of several sizes (AprilTag 36h11 0.08 m wide, 0.4 to 2.5 m away,
// tilted up to 29 degrees and turned about their normal), with quad_sigma 0, 0.8 and 1.0: how many
// of the images it finds the tag in, and its median CPU time. This is what chose the estimator's
// quad_sigma: blurring more cuts the time on noisy images further but loses small tags.
struct DetectionRow {
  double distance_m = 0.0, width_px = 0.0;
  std::vector<std::pair<int, Summary>> found_and_time;  // per quad_sigma
};

const std::vector<float> kDetectionSigmas = {0.0f, 0.8f, 1.0f};

std::vector<DetectionRow> MeasureDetection(const Flags& flags) {
  const sim::TargetCameraOptions options = CameraOptions(flags);
  sim::TargetCamera camera(options);
  vision::AprilTagOptions tag;
  tag.quad_decimate = flags.quad_decimate;
  std::vector<DetectionRow> rows;
  for (const double distance : {0.4, 0.7, 1.0, 1.5, 2.0, 2.5}) {
    std::vector<vision::GrayImage> images;
    for (int k = 0; k < flags.detection_images; ++k) {
      Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
      const Eigen::Vector3d axis(std::cos(k), std::sin(k), 0.0);
      cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() *
                     Eigen::AngleAxisd(0.5 * std::sin(0.7 * k), axis).toRotationMatrix() *
                     Eigen::AngleAxisd(k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      cMo.translation() =
          distance * Eigen::Vector3d(0.1 * std::sin(0.2 * k), 0.1 * std::cos(0.3 * k), 1.0);
      images.push_back(camera.Render(cMo));
    }
    DetectionRow row;
    row.distance_m = distance;
    row.width_px = options.px * options.tag_size_m / distance;
    vpImage<unsigned char> visp_image(static_cast<unsigned>(options.height),
                                      static_cast<unsigned>(options.width));
    for (const float quad_sigma : kDetectionSigmas) {
      vpDetectorAprilTag detector(vpDetectorAprilTag::TAG_36h11, vpDetectorAprilTag::HOMOGRAPHY);
      Configure(detector, tag, quad_sigma);
      int found = 0;
      std::vector<double> seconds;
      for (const vision::GrayImage& image : images) {
        std::copy(image.pixels.begin(), image.pixels.end(), visp_image.bitmap);
        const double start = ThreadCpuSeconds();
        const bool detected = detector.detect(visp_image) && detector.getNbObjects() == 1;
        seconds.push_back(ThreadCpuSeconds() - start);
        found += detected;
      }
      row.found_and_time.emplace_back(found, Summarize(seconds));
    }
    rows.push_back(row);
  }
  return rows;
}

std::string Hostname() {
  char name[256] = {};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

std::string CpuModel() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

// A board for the boards' loop: its texture, its centre in its own frame o (metres) and its
// estimator.
struct Board {
  std::string name;
  test::PlaneTexture texture;
  Eigen::Vector2d centre_o;
  std::function<vision::TargetObservation(const vision::GrayImage&,
                                          const vision::CameraIntrinsics&)>
      estimate;
};

std::vector<Board> Boards() {
  const vision::CharucoOptions charuco = test::SevenByFiveCharuco();
  vision::ChessboardOptions chessboard;
  chessboard.cols = 9;
  chessboard.rows = 6;
  chessboard.square_size_m = 0.03;
  vision::ArucoGridOptions aruco;
  aruco.markers_x = 5;
  aruco.markers_y = 4;
  aruco.marker_m = 0.04;
  aruco.separation_m = 0.01;
  aruco.dictionary = "4X4_50";
  return {
      {"ChArUco 7x5 (24 corners)",
       test::CharucoTexture(charuco),
       {0.105, 0.075},
       [charuco](const vision::GrayImage& image, const vision::CameraIntrinsics& intrinsics) {
         return vision::EstimateCharucoPose(image, intrinsics, charuco);
       }},
      {"chessboard 9x6 (54 corners)",
       test::ChessboardTexture(9, 6, 0.03),
       {0.12, 0.075},
       [chessboard](const vision::GrayImage& image, const vision::CameraIntrinsics& intrinsics) {
         return vision::EstimateChessboardPose(image, intrinsics, chessboard);
       }},
      {"ArUco grid 5x4 (80 corners)",
       test::ArucoGridTexture(aruco),
       {0.12, 0.095},
       [aruco](const vision::GrayImage& image, const vision::CameraIntrinsics& intrinsics) {
         return vision::EstimateArucoGridPose(image, intrinsics, aruco);
       }},
  };
}

struct BoardFigures {
  std::string name;
  LoopFigures loop;
};

// Each board's images along the trajectory (its centre where the tag's centre is: its frame o,
// x right, y down, z into the board, is the tag's frame turned by pi about x), then the loop on
// them with the board's estimator.
std::vector<BoardFigures> MeasureBoards(const Flags& flags, const sim::TargetCameraOptions& camera,
                                        const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<BoardFigures> figures;
  const vision::CameraIntrinsics intrinsics = Intrinsics(camera);
  std::mt19937 rng(1);
  for (const Board& board : Boards()) {
    Eigen::Isometry3d tag_M_board = Eigen::Isometry3d::Identity();
    tag_M_board.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    tag_M_board.translation() = Eigen::Vector3d(-board.centre_o.x(), board.centre_o.y(), 0.0);
    std::vector<eyeloop_msgs::camera_image_t> messages;
    for (int k = 0; k < flags.board_images; ++k) {
      const Eigen::Isometry3d& cMt =
          poses[static_cast<size_t>(k) * poses.size() / static_cast<size_t>(flags.board_images)];
      messages.push_back(
          ToMessage(test::RenderPlane(intrinsics, camera.width, camera.height, cMt * tag_M_board,
                                      board.texture, &rng, 2.0, 0.0, 2)));
      messages.back().seq = static_cast<std::int64_t>(messages.size());
    }
    servo::ServoNodeOptions options = NodeOptions(camera, flags);
    options.target = board.estimate;
    figures.push_back({board.name, MeasureLoop(flags, options, messages)});
  }
  return figures;
}

}  // namespace

int main(int argc, char** argv) {
  const Flags flags = ParseFlags(argc, argv);
  const sim::TargetCameraOptions camera = CameraOptions(flags);
  const vision::AprilTagOptions tag = NodeOptions(camera, flags).tag;
  const std::vector<Eigen::Isometry3d> poses = Trajectory(flags.images);
  std::printf(
      "bench_loop_latency: %dx%d, %d rays per pixel, noise %.1f grey levels, "
      "quad_decimate %.1f, quad_sigma %.1f, %d images x %d repetitions; "
      "CPU %s, %ld cores online\n",
      camera.width, camera.height, camera.samples_per_pixel, camera.noise_grey_levels,
      tag.quad_decimate, tag.quad_sigma, flags.images, flags.repetitions, CpuModel().c_str(),
      sysconf(_SC_NPROCESSORS_ONLN));

  const Rows render = MeasureRender(flags, poses);
  PrintHeader("render: sim::TargetCamera::Render, per image");
  for (const auto& [what, summary] : render) PrintRow(what, summary);

  std::vector<eyeloop_msgs::camera_image_t> messages;
  {
    sim::TargetCamera target_camera(camera);
    for (const Eigen::Isometry3d& cMo : poses) {
      messages.push_back(ToMessage(target_camera.Render(cMo)));
      messages.back().seq = static_cast<std::int64_t>(messages.size());
    }
  }

  const LoopFigures loop = MeasureLoop(flags, NodeOptions(camera, flags), messages);
  PrintHeader("loop: ServoNode on memq://, per image");
  PrintRow("processing (image in handler -> command published), wall", loop.processing);
  PrintRow("handle (LCM decode + handler), wall", loop.handle_wall);
  PrintRow("handle (LCM decode + handler), thread CPU", loop.handle_cpu);
  std::printf("  %ld images, %ld detected, %ld commands\n", loop.images, loop.detected,
              loop.commands);

  const Rows breakdown = MeasureBreakdown(flags, camera, messages);
  PrintHeader("breakdown: stages timed separately, thread CPU time per image");
  for (const auto& [what, summary] : breakdown) PrintRow(what, summary);

  const std::vector<AccuracyFigures> accuracy = MeasureAccuracy(flags, camera, messages, poses);
  std::printf("accuracy: the estimator against the rendered poses (median / p99 / max)\n");
  for (const AccuracyFigures& row : accuracy) {
    std::printf(
        "  %-26s detected %ld/%zu  rotation %.4f / %.4f / %.4f deg  translation "
        "%.4f / %.4f / %.4f mm  corners %.4f / %.4f / %.4f px\n",
        row.name.c_str(), row.detected, messages.size(), row.rotation_deg.median,
        row.rotation_deg.p99, row.rotation_deg.max, row.translation_mm.median,
        row.translation_mm.p99, row.translation_mm.max, row.corner_px.median, row.corner_px.p99,
        row.corner_px.max);
  }

  std::vector<DetectionRow> detection;
  if (flags.detection_images > 0) {
    detection = MeasureDetection(flags);
    std::printf(
        "detection: ViSP's detector alone on %d images per distance, found / median CPU "
        "ms\n  %-22s",
        flags.detection_images, "tag (0.08 m)");
    for (const float quad_sigma : kDetectionSigmas) {
      std::printf("   quad_sigma %.1f     ", quad_sigma);
    }
    std::printf("\n");
    for (const DetectionRow& row : detection) {
      std::printf("  %.1f m, %5.1f px wide  ", row.distance_m, row.width_px);
      for (const auto& [found, time] : row.found_and_time) {
        std::printf("   %3d/%-3d %7.3f ms  ", found, flags.detection_images, time.median);
      }
      std::printf("\n");
    }
  }

  std::vector<BoardFigures> boards;
  if (flags.board_images > 0) {
    boards = MeasureBoards(flags, camera, poses);
    PrintHeader("boards: ServoNode on memq:// with a board's estimator (PBVS), per image");
    PrintRow("the single tag, processing (image in handler -> command published), wall",
             loop.processing);
    for (const BoardFigures& board : boards) {
      PrintRow(board.name + ", processing, wall", board.loop.processing);
      PrintRow(board.name + ", handle, thread CPU", board.loop.handle_cpu);
      std::printf("  %s: %ld images, %ld detected, %ld commands\n", board.name.c_str(),
                  board.loop.images, board.loop.detected, board.loop.commands);
    }
  }

  if (!flags.json.empty()) {
    nlohmann::ordered_json boards_json = nlohmann::ordered_json::object();
    for (const BoardFigures& board : boards) {
      boards_json[board.name] = {{"processing_wall", ToJson(board.loop.processing)},
                                 {"handle_cpu", ToJson(board.loop.handle_cpu)},
                                 {"images", board.loop.images},
                                 {"detected", board.loop.detected}};
    }
    nlohmann::ordered_json detection_json = nlohmann::ordered_json::array();
    for (const DetectionRow& row : detection) {
      nlohmann::ordered_json sigmas = nlohmann::ordered_json::array();
      for (size_t k = 0; k < kDetectionSigmas.size(); ++k) {
        sigmas.push_back({{"quad_sigma", kDetectionSigmas[k]},
                          {"found", row.found_and_time[k].first},
                          {"images", flags.detection_images},
                          {"cpu", ToJson(row.found_and_time[k].second)}});
      }
      detection_json.push_back(
          {{"distance_m", row.distance_m}, {"width_px", row.width_px}, {"quad_sigma", sigmas}});
    }
    nlohmann::ordered_json render_json = nlohmann::ordered_json::object();
    for (const auto& [what, summary] : render) render_json[what] = ToJson(summary);
    nlohmann::ordered_json breakdown_json = nlohmann::ordered_json::object();
    for (const auto& [what, summary] : breakdown) breakdown_json[what] = ToJson(summary);
    nlohmann::ordered_json accuracy_json = nlohmann::ordered_json::object();
    for (const AccuracyFigures& row : accuracy) {
      accuracy_json[row.name] = {{"detected", row.detected},
                                 {"rotation", ToJson(row.rotation_deg, "deg")},
                                 {"translation", ToJson(row.translation_mm, "mm")},
                                 {"corners_rms", ToJson(row.corner_px, "px")}};
    }
    const nlohmann::ordered_json json = {{"machine", {{"host", Hostname()}, {"cpu", CpuModel()}}},
                                         {"options",
                                          {{"width", camera.width},
                                           {"height", camera.height},
                                           {"samples_per_pixel", camera.samples_per_pixel},
                                           {"noise_grey_levels", camera.noise_grey_levels},
                                           {"quad_decimate", tag.quad_decimate},
                                           {"quad_sigma", tag.quad_sigma},
                                           {"images", flags.images},
                                           {"repetitions", flags.repetitions}}},
                                         {"render", render_json},
                                         {"loop",
                                          {{"processing_wall", ToJson(loop.processing)},
                                           {"handle_wall", ToJson(loop.handle_wall)},
                                           {"handle_cpu", ToJson(loop.handle_cpu)},
                                           {"images", loop.images},
                                           {"detected", loop.detected},
                                           {"commands", loop.commands}}},
                                         {"breakdown_cpu", breakdown_json},
                                         {"accuracy", accuracy_json},
                                         {"detection", detection_json},
                                         {"boards", boards_json}};
    std::ofstream out(flags.json);
    out << json.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "bench_loop_latency: cannot write %s\n", flags.json.c_str());
      return 1;
    }
  }
  bool all_answered = loop.detected == loop.images && loop.commands == loop.images;
  for (const BoardFigures& board : boards) {
    all_answered = all_answered && board.loop.detected == board.loop.images &&
                   board.loop.commands == board.loop.images;
  }
  if (!all_answered) {
    std::fprintf(stderr, "bench_loop_latency: not every image was detected and answered\n");
    return 1;
  }
  return 0;
}
