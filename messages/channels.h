// LCM channel names and nominal rates of eyeloop's nodes, in one place. Every node also takes
// --lcm-url (default: LCM's own default).
#pragma once

namespace eyeloop::messages {

/// eyeloop_msgs::robot_state_t from the robot, >= 200 Hz.
inline constexpr char kRobotStateChannel[] = "EYELOOP_ROBOT_STATE";
/// eyeloop_msgs::velocity_command_t to the robot, one per image (>= 30 Hz).
inline constexpr char kVelocityCommandChannel[] = "EYELOOP_VELOCITY_COMMAND";
/// eyeloop_msgs::camera_image_t from the camera, >= 30 Hz.
inline constexpr char kCameraImageChannel[] = "EYELOOP_CAMERA_IMAGE";
/// eyeloop_msgs::camera_info_t from the camera: with its first image, then every
/// kCameraInfoPeriodS.
inline constexpr char kCameraInfoChannel[] = "EYELOOP_CAMERA_INFO";
/// eyeloop_msgs::tag_detections_t, optional, one per image.
inline constexpr char kTagDetectionsChannel[] = "EYELOOP_TAG_DETECTIONS";
/// eyeloop_msgs::handeye_estimate_t, on every accepted estimate.
inline constexpr char kHandEyeEstimateChannel[] = "EYELOOP_HANDEYE_ESTIMATE";
/// eyeloop_msgs::servo_status_t, one per control iteration.
inline constexpr char kServoStatusChannel[] = "EYELOOP_SERVO_STATUS";

inline constexpr double kRobotStateRateHz = 200.0;
inline constexpr double kCameraRateHz = 30.0;
inline constexpr double kCameraInfoPeriodS = 1.0;
/// A command older than this is stale; with no valid command for this long the arm stops.
inline constexpr double kCommandTimeoutS = 0.1;

}  // namespace eyeloop::messages
