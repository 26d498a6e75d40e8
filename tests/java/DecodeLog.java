// Decodes every event of an LCM log the way lcm-spy does: the type found by the message's
// fingerprint among the LCM classes on the class path (lcm.spy.LCMTypeDatabase, which also prints
// what it scans), then printed field by field: "event <channel> <class> <field>=<value> ...",
// doubles as Double.toString (the shortest string that reads back as the same double);
// "event <channel> unknown" when no class has the fingerprint.
//   java -cp <dir of this class>:lcm.jar:ilogmr-lcmtypes.jar DecodeLog <log>
import java.io.ByteArrayInputStream;
import java.io.DataInputStream;
import java.io.EOFException;
import java.lang.reflect.Field;
import java.lang.reflect.Modifier;
import java.util.Arrays;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class DecodeLog {
  static String show(Object v) {
    if (v instanceof double[]) return Arrays.toString((double[]) v).replace(" ", "");
    if (v instanceof float[]) return Arrays.toString((float[]) v).replace(" ", "");
    if (v instanceof long[]) return Arrays.toString((long[]) v).replace(" ", "");
    if (v instanceof int[]) return Arrays.toString((int[]) v).replace(" ", "");
    if (v instanceof byte[]) return Arrays.toString((byte[]) v).replace(" ", "");
    return String.valueOf(v);
  }

  public static void main(String[] args) throws Exception {
    Log log = new Log(args[0], "r");
    LCMTypeDatabase types = new LCMTypeDatabase();
    while (true) {
      Log.Event ev;
      try {
        ev = log.readNext();
      } catch (EOFException e) {
        break;
      }
      long fingerprint = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
      Class<?> cls = types.getClassByFingerprint(fingerprint);
      if (cls == null) {
        System.out.println("event " + ev.channel + " unknown");
        continue;
      }
      Object msg = cls.getConstructor(byte[].class).newInstance((Object) ev.data);
      StringBuilder line = new StringBuilder("event " + ev.channel + " " + cls.getName());
      for (Field f : cls.getFields()) {
        if (Modifier.isStatic(f.getModifiers())) continue;
        line.append(' ').append(f.getName()).append('=').append(show(f.get(msg)));
      }
      System.out.println(line);
    }
    log.close();
  }
}
