// Any bytes as a time-stamped pose stream (io/pose_stream_csv.h), and the stream read against
// itself by the coarse time-offset search (calib/pose_streams.h): the reader returns or throws
// InputError, the search returns, nothing else (no crash, no other exception, no sanitizer
// report, no allocation a stream's times can blow up).
#include "calib/pose_streams.h"
#include "core/input_error.h"
#include "fuzz/fuzz_input_file.h"
#include "io/pose_stream_csv.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = eyeloop::fuzz::WriteInputFile(data, size, "stream.csv");
  try {
    const std::vector<eyeloop::calib::TimedPose> stream = eyeloop::io::ReadPoseStreamCsv(path);
    eyeloop::calib::CoarseTimeOffsetOptions options;
    options.range_s = 0.05;
    options.step_s = 0.01;
    (void)eyeloop::calib::CorrelateAngularSpeeds(stream, stream, options);
    (void)eyeloop::calib::PoseAt(stream, stream.front().t_s, 0.2);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
