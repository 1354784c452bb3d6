#include "sim/sim_robot_node.h"

#include "core/input_error.h"
#include "messages/camera_info_message.h"
#include "messages/channels.h"
#include "messages/lcm_wait.h"
#include "messages/validated_decode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <set>
#include <thread>
#include <utility>
#include <vector>

namespace eyeloop::sim {
namespace {

using SteadyClock = std::chrono::steady_clock;

// Microseconds since the Unix epoch, advancing with the steady clock from the moment it is
// made: the robot's clock in real time, immune to wall-clock steps during a run.
class WallClock {
 public:
  WallClock()
      : start_(SteadyClock::now()),
        start_utime_(std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count()) {}
  int64_t start_utime() const { return start_utime_; }
  int64_t NowUtime() const {
    return start_utime_ +
           std::chrono::duration_cast<std::chrono::microseconds>(SteadyClock::now() - start_)
               .count();
  }
  double ElapsedS() const {
    return std::chrono::duration<double>(SteadyClock::now() - start_).count();
  }

 private:
  SteadyClock::time_point start_;
  int64_t start_utime_;
};

}  // namespace

SimRobotNode::SimRobotNode(lcm::LCM& lcm, const SimRobotOptions& options)
    : lcm_(lcm), robot_(options) {
  if (!lcm_.good()) throw InputError("SimRobotNode: the LCM instance is not good (bad URL?)");
  subscription_ =
      lcm_.subscribe(messages::kVelocityCommandChannel, &SimRobotNode::HandleCommand, this);
  RestartSchedules();
}

SimRobotNode::~SimRobotNode() {
  if (subscription_ != nullptr) lcm_.unsubscribe(subscription_);
}

int64_t SimRobotNode::DueUtime(int64_t start_utime, int64_t index, double rate_hz) const {
  return start_utime + std::llround(static_cast<double>(index) * 1e6 / rate_hz);
}

void SimRobotNode::RestartSchedules() {
  schedule_start_utime_ = robot_.now_utime();
  state_index_ = 0;
  image_index_ = 0;
}

void SimRobotNode::HandleCommand(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  // The structure only: the command gate judges the contents (version, frame, finiteness, time,
  // session) and counts its refusals by its own reasons.
  const messages::Decoded<eyeloop_msgs::velocity_command_t> decoded =
      messages::DecodeWellFormed<eyeloop_msgs::velocity_command_t>(buffer->data,
                                                                   buffer->data_size);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!decoded) {
    drops_.Add(channel, decoded.rejection.kind);
    robot_.RefuseUndecodableCommand();
    return;
  }
  if (robot_.ReceiveCommand(*decoded.message).accepted) {
    last_accepted_command_utime_ = decoded.message->utime;
  }
}

messages::DropCounts SimRobotNode::drops() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return drops_;
}

void SimRobotNode::PublishStateIfDue() {
  const double rate_hz = robot_.options().state_rate_hz;
  const int64_t now = robot_.now_utime();
  if (now < DueUtime(schedule_start_utime_, state_index_, rate_hz)) return;
  const eyeloop_msgs::robot_state_t state = robot_.State();
  lcm_.publish(messages::kRobotStateChannel, &state);
  ++states_published_;
  last_state_utime_ = state.utime;
  do {
    ++state_index_;
  } while (DueUtime(schedule_start_utime_, state_index_, rate_hz) <= now);
}

void SimRobotNode::PublishCameraInfoIfDue(int64_t utime) {
  if (!robot_.options().publish_camera_info) return;
  const int64_t period_us = std::llround(1e6 * messages::kCameraInfoPeriodS);
  if (infos_published_ > 0 && utime - last_info_utime_ < period_us) return;
  const TargetCameraOptions& camera = robot_.options().camera;
  const eyeloop_msgs::camera_info_t info = messages::CameraInfoMessage(
      CameraIntrinsicsOf(camera), camera.width, camera.height, robot_.session_id(), utime);
  lcm_.publish(messages::kCameraInfoChannel, &info);
  ++infos_published_;
  last_info_utime_ = utime;
}

int64_t SimRobotNode::AdvanceToNextImage() {
  if (!robot_.options().publish_images) {
    throw InputError("SimRobotNode: lockstep needs the node's images (publish_images)");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const double rate_hz = robot_.options().camera_rate_hz;
  for (;;) {
    PublishStateIfDue();
    if (robot_.now_utime() >= DueUtime(schedule_start_utime_, image_index_, rate_hz)) {
      if (!DropsImage(robot_.options(), image_index_)) break;
      ++images_dropped_;
      const int64_t now = robot_.now_utime();
      do {
        ++image_index_;
      } while (DueUtime(schedule_start_utime_, image_index_, rate_hz) <= now);
      continue;
    }
    robot_.Step();
  }
  if (robot_.TagOccluded()) ++images_occluded_;
  // The slots run on the robot's clock; the image carries the camera's stamp.
  const int64_t capture_utime = robot_.now_utime();
  eyeloop_msgs::camera_image_t image = robot_.Image();
  image.seq = images_published_ + 1;
  PublishCameraInfoIfDue(image.utime);
  lcm_.publish(messages::kCameraImageChannel, &image);
  ++images_published_;
  do {
    ++image_index_;
  } while (DueUtime(schedule_start_utime_, image_index_, rate_hz) <= capture_utime);
  return image.utime;
}

RunEnd SimRobotNode::RunLockstep(const std::atomic<bool>& stop, double max_wait_s) {
  if (!std::isfinite(max_wait_s) || !(max_wait_s > 0.0)) {
    throw InputError("SimRobotNode::RunLockstep: max_wait_s must be finite and > 0, got " +
                     std::to_string(max_wait_s));
  }
  while (!stop) {
    const int64_t image_utime = AdvanceToNextImage();
    const auto deadline = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                                   std::chrono::duration<double>(max_wait_s));
    while (!stop && last_accepted_command_utime_ < image_utime) {
      const double remaining_ms =
          std::chrono::duration<double, std::milli>(deadline - SteadyClock::now()).count();
      if (remaining_ms <= 0.0) break;
      // At most 50 ms at a time, to see `stop` (a signal also ends the wait early).
      const auto timeout = std::chrono::milliseconds(
          static_cast<int>(std::clamp(std::ceil(remaining_ms), 1.0, 50.0)));
      if (messages::WaitAndHandle(lcm_, timeout) == messages::LcmWait::kFailed) {
        return RunEnd::kLcmFailed;
      }
    }
  }
  return RunEnd::kStopped;
}

RealTimeStatistics SimRobotNode::RunRealTime(const std::atomic<bool>& stop, int render_threads) {
  if (render_threads < 1 || render_threads > 8) {
    throw InputError("SimRobotNode::RunRealTime: render_threads must be in 1..8, got " +
                     std::to_string(render_threads));
  }
  // The cameras first: making one takes tens of milliseconds.
  std::vector<std::unique_ptr<TargetCamera>> cameras;
  const int renderers_wanted = robot_.options().publish_images ? render_threads : 0;
  for (int i = 0; i < renderers_wanted; ++i) {
    TargetCameraOptions camera_options = robot_.options().camera;
    camera_options.seed += static_cast<std::uint32_t>(i);
    cameras.push_back(std::make_unique<TargetCamera>(camera_options));
  }
  const WallClock clock;
  const int64_t states_before = states_published_;
  const int64_t images_before = images_published_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    robot_.RestartClockAt(std::max(clock.start_utime(), robot_.now_utime()));
    RestartSchedules();
    PublishStateIfDue();
  }
  const int64_t start_utime = robot_.now_utime();
  const double camera_rate_hz = robot_.options().camera_rate_hz;
  const auto due_utime = [&](int64_t slot) { return DueUtime(start_utime, slot, camera_rate_hz); };

  // The image slots (slot k due at start + k / camera_rate_hz) are claimed in order by
  // `render_threads` renderers, each with its own TargetCamera (seeds camera.seed + i): a renderer
  // claims the next slot (skipping those already a period late), waits for its due time,
  // snapshots the pose under mutex_, renders, and publishes once every earlier claimed slot has
  // been published, so that images go out in order.
  RealTimeStatistics statistics;
  std::mutex slots_mutex;  // guards the next four and statistics' image fields
  std::condition_variable published;
  int64_t next_slot = 0;
  std::set<int64_t> claimed;  // slots claimed and not yet published or dropped
  double render_total_s = 0.0;
  int64_t rendered = 0;
  int64_t first_image_utime = 0, last_image_utime = 0;
  std::atomic<bool> finished{false};
  std::atomic<bool> render_failed{false};
  std::exception_ptr render_error;  // written before render_failed is set
  const auto running = [&] { return !stop && !finished && !render_failed; };
  const auto render = [&](TargetCamera& camera) {
    while (running()) {
      int64_t slot;
      {
        std::lock_guard<std::mutex> lock(slots_mutex);
        slot = next_slot;
        for (const int64_t now = clock.NowUtime(); due_utime(slot + 1) <= now; ++slot) {
          ++statistics.images_skipped;
        }
        next_slot = slot + 1;
        if (DropsImage(robot_.options(), slot)) {
          ++images_dropped_;
          continue;
        }
        claimed.insert(slot);
      }
      for (int64_t wait_us; running() && (wait_us = due_utime(slot) - clock.NowUtime()) > 0;) {
        std::this_thread::sleep_for(std::chrono::microseconds(std::min<int64_t>(wait_us, 10000)));
      }
      Eigen::Isometry3d cMo;
      int64_t utime;
      bool occluded;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        cMo = robot_.RenderedTagInCamera();
        occluded = robot_.TagOccluded();
        utime = robot_.CameraStampUtime(robot_.now_utime());
      }
      const auto render_start = SteadyClock::now();
      vision::GrayImage image = running() ? camera.Render(cMo) : vision::GrayImage();
      const double render_s =
          std::chrono::duration<double>(SteadyClock::now() - render_start).count();
      std::unique_lock<std::mutex> lock(slots_mutex);
      published.wait(lock, [&] { return *claimed.begin() == slot || !running(); });
      if (running()) {
        const eyeloop_msgs::camera_image_t message =
            ToCameraImage(std::move(image), utime, images_published_ + 1, robot_.session_id());
        PublishCameraInfoIfDue(utime);
        lcm_.publish(messages::kCameraImageChannel, &message);
        if (images_published_ == images_before) first_image_utime = utime;
        last_image_utime = utime;
        ++images_published_;
        if (occluded) ++images_occluded_;
        render_total_s += render_s;
        statistics.max_render_s = std::max(statistics.max_render_s, render_s);
        ++rendered;
      }
      claimed.erase(slot);
      published.notify_all();
    }
  };
  std::vector<std::thread> renderers;
  for (int i = 0; i < renderers_wanted; ++i) {
    renderers.emplace_back([&, i] {
      try {
        render(*cameras[i]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(slots_mutex);
        if (!render_failed) render_error = std::current_exception();
        render_failed = true;
        published.notify_all();
      }
    });
  }
  const auto join_renderers = [&] {
    {
      std::lock_guard<std::mutex> lock(slots_mutex);
      finished = true;
    }
    published.notify_all();
    for (std::thread& renderer : renderers) renderer.join();
  };

  // The physics, the states and the commands, in this thread.
  try {
    while (!stop && !render_failed) {
      int64_t next_step_utime;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        const int64_t now = clock.NowUtime();
        while (robot_.NextStepUtime() <= now) {
          robot_.Step();
          PublishStateIfDue();
        }
        next_step_utime = robot_.NextStepUtime();
      }
      messages::LcmWait wait = messages::WaitAndHandle(
          lcm_, std::chrono::microseconds(next_step_utime - clock.NowUtime()));
      if (wait == messages::LcmWait::kHandled) messages::HandlePending(lcm_, &wait);
      if (wait == messages::LcmWait::kFailed) {
        statistics.end = RunEnd::kLcmFailed;
        break;
      }
    }
  } catch (...) {
    join_renderers();
    throw;
  }
  // Rates over the run proper, without the images still being rendered at the stop.
  const double wall_s = clock.ElapsedS();
  int64_t states, images;
  double state_span_s, image_span_s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    states = states_published_ - states_before;
    state_span_s = static_cast<double>(last_state_utime_ - start_utime) * 1e-6;
  }
  {
    std::lock_guard<std::mutex> lock(slots_mutex);
    images = images_published_ - images_before;
    image_span_s = static_cast<double>(last_image_utime - first_image_utime) * 1e-6;
  }
  join_renderers();
  if (render_failed) std::rethrow_exception(render_error);
  statistics.wall_s = wall_s;
  statistics.states = states;
  statistics.images = images;
  statistics.state_span_s = state_span_s;
  statistics.image_span_s = image_span_s;
  statistics.mean_render_s = rendered > 0 ? render_total_s / rendered : 0.0;
  return statistics;
}

}  // namespace eyeloop::sim
