// libFuzzer target: arbitrary bytes as each of eyeloop's LCM message types
// (messages/validated_decode.h). Nothing may crash, leak or allocate beyond the input's size;
// a message that passes DecodeValid must encode back to exactly the bytes it came from (the
// validation walked the same fields as lcm-gen's decoder), and one DecodeValid accepts
// DecodeWellFormed must accept too.
#include "messages/validated_decode.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

template <typename Message>
void Check(const std::uint8_t* data, std::size_t size) {
  using eyeloop::messages::DecodeValid;
  using eyeloop::messages::DecodeWellFormed;
  const eyeloop::messages::Decoded<Message> valid = DecodeValid<Message>(data, size);
  const eyeloop::messages::Decoded<Message> well_formed = DecodeWellFormed<Message>(data, size);
  if (valid && !well_formed) std::abort();
  if (!well_formed) return;
  const int length = well_formed.message->getEncodedSize();
  if (length != static_cast<int>(size)) std::abort();
  std::vector<std::uint8_t> encoded(size);
  if (well_formed.message->encode(encoded.data(), 0, length) != length) std::abort();
  if (size > 0 && std::memcmp(encoded.data(), data, size) != 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Check<eyeloop_msgs::camera_image_t>(data, size);
  Check<eyeloop_msgs::robot_state_t>(data, size);
  Check<eyeloop_msgs::velocity_command_t>(data, size);
  Check<eyeloop_msgs::servo_status_t>(data, size);
  Check<eyeloop_msgs::tag_detections_t>(data, size);
  Check<eyeloop_msgs::handeye_estimate_t>(data, size);
  Check<eyeloop_msgs::camera_info_t>(data, size);
  return 0;
}
