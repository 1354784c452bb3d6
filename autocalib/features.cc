#include "autocalib/features.h"

#include "core/input_error.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>

namespace eyeloop::autocalib {
namespace {

void ValidateOptions(const FeatureOptions& options) {
  if (options.max_features <= 0) throw InputError("features: max_features must be > 0");
  if (!(options.contrast_threshold > 0.0)) {
    throw InputError("features: contrast_threshold must be > 0");
  }
  if (!(options.ratio > 0.0 && options.ratio <= 1.0)) {
    throw InputError("features: the ratio test's ratio must be in (0, 1]");
  }
}

cv::Mat DescriptorMatrix(const ImageFeatures& features) {
  // A view, not a copy: the matcher only reads it.
  return cv::Mat(features.size(), ImageFeatures::kDescriptorSize, CV_32F,
                 const_cast<float*>(features.descriptors.data()));
}

// For each row of `query`, its nearest neighbour in `train` when it passes the ratio test, else -1.
std::vector<int> RatioNeighbours(const cv::Mat& query, const cv::Mat& train, double ratio) {
  std::vector<int> neighbour(query.rows, -1);
  if (query.empty() || train.rows < 2) return neighbour;
  std::vector<std::vector<cv::DMatch>> candidates;
  cv::BFMatcher(cv::NORM_L2).knnMatch(query, train, candidates, 2);
  for (const std::vector<cv::DMatch>& pair : candidates) {
    if (pair.size() == 2 && pair[0].distance < ratio * pair[1].distance) {
      neighbour[pair[0].queryIdx] = pair[0].trainIdx;
    }
  }
  return neighbour;
}

}  // namespace

ImageFeatures DetectFeatures(const vision::GrayImage& image, const FeatureOptions& options) {
  vision::ValidateGrayImage(image);
  ValidateOptions(options);
  const cv::Mat pixels(image.height, image.width, CV_8UC1,
                       const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(pixels, cv::noArray(), keypoints, descriptors);

  ImageFeatures features;
  features.image_name = image.name;
  features.pixels.reserve(keypoints.size());
  features.descriptors.reserve(keypoints.size() * ImageFeatures::kDescriptorSize);
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    features.pixels.emplace_back(keypoints[i].pt.x, keypoints[i].pt.y);
    const float* row = descriptors.ptr<float>(static_cast<int>(i));
    features.descriptors.insert(features.descriptors.end(), row,
                                row + ImageFeatures::kDescriptorSize);
  }
  return features;
}

std::vector<vision::FeatureMatch> MatchFeatures(const ImageFeatures& first, const ImageFeatures& second,
                                        const FeatureOptions& options) {
  ValidateOptions(options);
  for (const ImageFeatures* features : {&first, &second}) {
    if (features->descriptors.size() !=
        features->pixels.size() * static_cast<std::size_t>(ImageFeatures::kDescriptorSize)) {
      throw InputError(features->image_name + ": features have " +
                       std::to_string(features->descriptors.size()) + " descriptor values for " +
                       std::to_string(features->pixels.size()) + " keypoints");
    }
  }
  const cv::Mat first_descriptors = DescriptorMatrix(first);
  const cv::Mat second_descriptors = DescriptorMatrix(second);
  const std::vector<int> forward =
      RatioNeighbours(first_descriptors, second_descriptors, options.ratio);
  const std::vector<int> backward =
      RatioNeighbours(second_descriptors, first_descriptors, options.ratio);
  std::vector<vision::FeatureMatch> matches;
  for (int i = 0; i < static_cast<int>(forward.size()); ++i) {
    const int j = forward[i];
    if (j >= 0 && backward[j] == i) matches.emplace_back(i, j);
  }
  return matches;
}

}  // namespace eyeloop::autocalib
