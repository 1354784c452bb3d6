#include "app/servo_log.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"
#include "core/units.h"

#include <cstdio>
#include <cstdlib>
#include <iomanip>

namespace eyeloop::app {
namespace {

const char* StateName(servo::ServoState state) {
  switch (state) {
    case servo::ServoState::kWaiting:
      return "waiting";
    case servo::ServoState::kServoing:
      return "servoing";
    case servo::ServoState::kConverged:
      return "converged";
    case servo::ServoState::kTargetLost:
      return "target_lost";
  }
  return "unknown";
}

}  // namespace

ServoLog::ServoLog(const std::string& path) : path_(path), file_(path) {
  if (!file_) throw InputError(path + ": cannot write the servo log");
  file_ << "time_s,goal,state,detected,error_norm,translation_error_m,rotation_error_deg,gain,"
           "c_vx,c_vy,c_vz,c_wx,c_wy,c_wz,e_vx,e_vy,e_vz,e_wx,e_wy,e_wz,processing_ms,"
           "true_translation_error_m,true_rotation_error_deg,true_fMe_x,true_fMe_y,true_fMe_z,"
           "excitation,motion_accepted,handeye_updated,eMc_tx,eMc_ty,eMc_tz,eMc_qw,eMc_qx,eMc_qy,"
           "eMc_qz,true_handeye_error_deg,true_handeye_error_m\n";
  file_ << std::setprecision(9);
}

void ServoLog::Add(const servo::ServoIteration& iteration,
                   const std::optional<SimulatorTruth>& truth) {
  if (!first_utime_) first_utime_ = iteration.image_utime;
  const servo::ServoStep& step = iteration.step;
  file_ << 1e-6 * static_cast<double>(iteration.image_utime - *first_utime_) << ","
        << iteration.goal_index << "," << StateName(iteration.state) << ","
        << (iteration.detected ? 1 : 0) << "," << step.error_norm << "," << step.translation_error_m
        << "," << step.rotation_error_rad / kDegree << "," << step.gain;
  for (int i = 0; i < 6; ++i) file_ << "," << step.camera_twist(i);
  for (int i = 0; i < 6; ++i) file_ << "," << step.end_effector_twist(i);
  file_ << "," << 1e3 * iteration.processing_s;
  if (truth) {
    const servo::TagPoseError error = servo::MeasureTagPoseError(truth->cMo, truth->cdMo);
    file_ << "," << error.translation_m << "," << error.rotation_rad / kDegree;
    for (int i = 0; i < 3; ++i) file_ << "," << truth->fMe.translation()(i);
  } else {
    file_ << ",,,,,";
  }
  const Eigen::Isometry3d& eMc = iteration.eMc_used;
  file_ << "," << iteration.excitation << "," << (iteration.motion_accepted ? 1 : 0) << ","
        << (iteration.handeye_updated ? 1 : 0);
  for (int i = 0; i < 3; ++i) file_ << "," << eMc.translation()(i);
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(eMc.linear());
  for (int i = 0; i < 4; ++i) file_ << "," << q(i);
  if (truth) {
    file_ << "," << eyeloop::RotationAngle(truth->eMc.linear().transpose() * eMc.linear()) / kDegree
          << "," << (eMc.translation() - truth->eMc.translation()).norm();
  } else {
    file_ << ",,";
  }
  file_ << "\n";
}

std::string PlotServoLog(const std::string& csv_path, const std::string& png_path) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    return "gnuplot is not installed (Debian package gnuplot-nox)";
  }
  const std::string script_path = png_path + ".gnuplot";
  {
    std::ofstream script(script_path);
    if (!script) return script_path + ": cannot write";
    script << "set terminal pngcairo size 1200,1300 noenhanced\n"
           << "set output '" << png_path << "'\n"
           << "set datafile separator ','\n"
           << "set key autotitle columnhead\n"
           << "set multiplot layout 4,1 title 'eyeloop servo'\n"
           << "set logscale y\nset ylabel 'true error'\nset xlabel 'time (s)'\n"
           << "plot '" << csv_path << "' using 1:($22*1000) with lines title 'translation (mm)', "
           << "'' using 1:23 with lines title 'rotation (deg)'\n"
           << "unset logscale y\nset ylabel 'end-effector twist'\n"
           << "plot for [c=15:20] '" << csv_path << "' using 1:c with lines\n"
           << "set ylabel 'flange position (m)'\n"
           << "plot for [c=24:26] '" << csv_path << "' using 1:c with lines\n"
           << "set logscale y\nset ylabel 'servo eMc vs true mount'\n"
           << "plot '" << csv_path << "' using 1:37 with lines title 'rotation (deg)', "
           << "'' using 1:($38*1000) with lines title 'translation (mm)'\n"
           << "unset multiplot\n";
  }
  const std::string command = "gnuplot '" + script_path + "' 2>&1";
  const int status = std::system(command.c_str());
  std::remove(script_path.c_str());
  if (status != 0) return "gnuplot failed on " + script_path;
  return "";
}

}  // namespace eyeloop::app
