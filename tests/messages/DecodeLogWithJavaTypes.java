// Decodes every event of an LCM log written by eyeloop's C++ encoders with eyeloop's Java types
// (build/share/java/eyeloop-lcm-types.jar), finding each event's type by its fingerprint (the
// first 8 bytes) as lcm-spy does. Prints the channel and type of each event; exits 1 when an
// event has no Java type or does not decode, or when a type of the jar is missing from the log.
// Usage: java -cp lcm.jar:eyeloop-lcm-types.jar:. DecodeLogWithJavaTypes LOG
import java.io.EOFException;
import java.nio.ByteBuffer;
import java.util.HashMap;
import java.util.Map;
import java.util.TreeSet;
import lcm.logging.Log;

public class DecodeLogWithJavaTypes {
  public static void main(String[] args) throws Exception {
    final Class<?>[] types = {
        eyeloop_msgs.camera_image_t.class,
        eyeloop_msgs.camera_info_t.class,
        eyeloop_msgs.handeye_estimate_t.class,
        eyeloop_msgs.robot_state_t.class,
        eyeloop_msgs.servo_status_t.class,
        eyeloop_msgs.tag_detections_t.class,
        eyeloop_msgs.velocity_command_t.class,
    };
    final Map<Long, Class<?>> byFingerprint = new HashMap<>();
    for (Class<?> type : types) {
      byFingerprint.put(type.getField("LCM_FINGERPRINT").getLong(null), type);
    }
    final Log log = new Log(args[0], "r");
    final TreeSet<String> seen = new TreeSet<>();
    int failed = 0;
    for (;;) {
      final Log.Event event;
      try {
        event = log.readNext();
      } catch (EOFException end) {
        break;
      }
      final long fingerprint = event.data.length >= 8 ? ByteBuffer.wrap(event.data).getLong() : 0;
      final Class<?> type = byFingerprint.get(fingerprint);
      if (type == null) {
        System.out.println(
            event.channel + ": no Java type has the fingerprint " + Long.toHexString(fingerprint));
        ++failed;
        continue;
      }
      try {
        type.getConstructor(byte[].class).newInstance((Object) event.data);
      } catch (ReflectiveOperationException error) {
        System.out.println(
            event.channel + ": " + type.getSimpleName() + " does not decode: " + error.getCause());
        ++failed;
        continue;
      }
      seen.add(type.getSimpleName());
      System.out.println(event.channel + ": " + type.getSimpleName());
    }
    System.out.println(
        seen.size() + " of " + types.length + " types decoded, " + failed + " events not");
    System.exit(failed == 0 && seen.size() == types.length ? 0 : 1);
  }
}
