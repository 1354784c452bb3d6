#include "peers/peer_methods.h"

#include "calib/kronecker.h"
#include "core/input_error.h"
#include "core/stdout_capture.h"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/vision/vpHandEyeCalibration.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

namespace eyeloop::peers {

using calib::HandEyeEstimate;
using calib::Observability;
using calib::Station;

namespace {

cv::Mat ToCvRotation(const Eigen::Matrix3d& R) {
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = R(i, j);
  }
  return m;
}

cv::Mat ToCvVector(const Eigen::Vector3d& t) {
  cv::Mat m(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) m.at<double>(i) = t(i);
  return m;
}

vpHomogeneousMatrix ToVisp(const Eigen::Isometry3d& pose) {
  vpHomogeneousMatrix m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i][j] = pose.linear()(i, j);
    m[i][3] = pose.translation()(i);
  }
  return m;
}


bool IsRigid(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d R = pose.linear();
  return pose.matrix().allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0.0;
}

HandEyeEstimate Finish(HandEyeEstimate estimate) {
  if (!IsRigid(estimate.eMc)) {
    estimate.observability = Observability::kUnobservable;
    estimate.message = estimate.method + " returned a non-finite or non-rigid transform";
  }
  return estimate;
}

HandEyeEstimate CalibrateWithOpenCv(const std::vector<Station>& stations, PeerMethod method) {
  static const cv::HandEyeCalibrationMethod kMethods[] = {
      cv::CALIB_HAND_EYE_TSAI, cv::CALIB_HAND_EYE_PARK, cv::CALIB_HAND_EYE_HORAUD,
      cv::CALIB_HAND_EYE_ANDREFF, cv::CALIB_HAND_EYE_DANIILIDIS};
  std::vector<cv::Mat> R_gripper2base, t_gripper2base, R_target2cam, t_target2cam;
  for (const Station& station : stations) {
    R_gripper2base.push_back(ToCvRotation(station.fMe.linear()));
    t_gripper2base.push_back(ToCvVector(station.fMe.translation()));
    R_target2cam.push_back(ToCvRotation(station.cMo.linear()));
    t_target2cam.push_back(ToCvVector(station.cMo.translation()));
  }
  HandEyeEstimate estimate;
  estimate.method = ToString(method);
  cv::Mat R_cam2gripper, t_cam2gripper;
  try {
    cv::calibrateHandEye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, R_cam2gripper,
                         t_cam2gripper, kMethods[static_cast<int>(method)]);
  } catch (const cv::Exception& error) {
    estimate.message = estimate.method + " failed: " + error.what();
    return estimate;
  }
  if (R_cam2gripper.rows != 3 || t_cam2gripper.rows != 3) {
    estimate.message = estimate.method + " returned no transform";
    return estimate;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) estimate.eMc.linear()(i, j) = R_cam2gripper.at<double>(i, j);
    estimate.eMc.translation()(i) = t_cam2gripper.at<double>(i);
  }
  estimate.observability = Observability::kFull;
  return Finish(estimate);
}

HandEyeEstimate CalibrateWithVisp(const std::vector<Station>& stations) {
  std::vector<vpHomogeneousMatrix> cMo, rMe;
  for (const Station& station : stations) {
    cMo.push_back(ToVisp(station.cMo));
    rMe.push_back(ToVisp(station.fMe));
  }
  HandEyeEstimate estimate;
  estimate.method = "visp";
  vpHomogeneousMatrix eMc;
  int status = -1;
  {
    // ViSP 3.5 prints its intermediate results to std::cout; a library must not.
    const StandardOutputCapture silenced;
    try {
      status = vpHandEyeCalibration::calibrate(cMo, rMe, eMc);
    } catch (const std::exception& error) {
      estimate.message = std::string("visp failed: ") + error.what();
      return estimate;
    }
  }
  if (status != 0) {
    estimate.message =
        "visp failed: vpHandEyeCalibration::calibrate returned " + std::to_string(status);
    return estimate;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) estimate.eMc.linear()(i, j) = eMc[i][j];
    estimate.eMc.translation()(i) = eMc[i][3];
  }
  estimate.observability = Observability::kFull;
  return Finish(estimate);
}

// The peers give an answer whatever the data: near-identical stations get a translation of
// kilometres, motions no rigid eMc explains a rotation. Their answer is judged like eyeloop's:
// its residuals measured on the motions, and its verdict the one eyeloop's linear method
// (kronecker.h) finds on the same stations; what the data do not determine is not reported.
// Data that determine nothing, or that no rigid eMc explains, are said to be so even when the
// peer failed on them: that is the more useful message.
HandEyeEstimate Judged(HandEyeEstimate peer, const std::vector<Station>& stations) {
  const HandEyeEstimate verdict = calib::SolveLinear(stations);
  const std::string note = peer.method + "'s answer is judged by what the motions determine: ";
  if (verdict.IsRotationUsable()) {
    if (!peer.IsRotationUsable()) return peer;
    calib::FillMotionResiduals(stations, peer.eMc, 1.0, &peer);
  }
  switch (verdict.observability) {
    case Observability::kFull:
      return peer;
    case Observability::kTranslationUpToLine: {
      const Eigen::Vector3d axis = verdict.free_translation_axis.value();
      peer.observability = Observability::kTranslationUpToLine;
      peer.free_translation_axis = axis;
      peer.eMc.translation() -= axis.dot(peer.eMc.translation()) * axis;
      peer.message = note + verdict.message;
      return peer;
    }
    case Observability::kRotationOnly:
      peer.observability = Observability::kRotationOnly;
      peer.eMc.translation().setZero();
      peer.message = note + verdict.message;
      return peer;
    case Observability::kUnobservable:
    case Observability::kInconsistent:
      break;
  }
  peer.observability = verdict.observability;
  peer.eMc = Eigen::Isometry3d::Identity();
  peer.message = note + verdict.message;
  peer.motion_count = verdict.motion_count;
  return peer;
}

}  // namespace

const std::vector<PeerMethod>& AllPeerMethods() {
  static const std::vector<PeerMethod> methods = {
      PeerMethod::kOpenCvTsai,    PeerMethod::kOpenCvPark,       PeerMethod::kOpenCvHoraud,
      PeerMethod::kOpenCvAndreff, PeerMethod::kOpenCvDaniilidis, PeerMethod::kVisp};
  return methods;
}

std::string ToString(PeerMethod method) {
  switch (method) {
    case PeerMethod::kOpenCvTsai:
      return "opencv-tsai";
    case PeerMethod::kOpenCvPark:
      return "opencv-park";
    case PeerMethod::kOpenCvHoraud:
      return "opencv-horaud";
    case PeerMethod::kOpenCvAndreff:
      return "opencv-andreff";
    case PeerMethod::kOpenCvDaniilidis:
      return "opencv-daniilidis";
    case PeerMethod::kVisp:
      return "visp";
  }
  return "visp";
}

PeerMethod ParsePeerMethod(const std::string& name) {
  std::string valid;
  for (PeerMethod method : AllPeerMethods()) {
    if (ToString(method) == name) return method;
    valid += (valid.empty() ? "" : ", ") + ToString(method);
  }
  throw InputError("unknown method '" + name + "' (valid: " + valid + ")");
}

HandEyeEstimate CalibrateWithPeer(const std::vector<Station>& stations, PeerMethod method) {
  calib::ValidateStations(stations);
  return Judged(method == PeerMethod::kVisp ? CalibrateWithVisp(stations)
                                            : CalibrateWithOpenCv(stations, method),
                stations);
}

}  // namespace eyeloop::peers
