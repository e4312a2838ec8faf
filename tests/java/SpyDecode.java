/* Decodes an LCM log the way lcm-spy does, headless: lcm-spy's own type lookup
 * (lcm.spy.LCMTypeDatabase: every LCM class on the class path, by fingerprint) and each
 * class's byte[] constructor. Prints, per channel, the type found and the message count,
 * then the fields of each channel's first message (as lcm-spy's panel shows them), and
 * exits 1 if any message had no type or did not decode.
 *
 *   java -cp lcm.jar:drl_types.jar:spy_decode.jar SpyDecode LOG */
import java.io.DataInputStream;
import java.io.ByteArrayInputStream;
import java.lang.reflect.Field;
import java.util.Map;
import java.util.TreeMap;

import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class SpyDecode {
    public static void main(String[] args) throws Exception {
        if (args.length != 1) {
            System.err.println("usage: SpyDecode LOG");
            System.exit(2);
        }
        LCMTypeDatabase db = new LCMTypeDatabase();
        Log log = new Log(args[0], "r");
        Map<String, String> type = new TreeMap<>();
        Map<String, Integer> count = new TreeMap<>();
        Map<String, Object> first = new TreeMap<>();
        int bad = 0;
        while (true) {
            Log.Event ev;
            try {
                ev = log.readNext();
            } catch (java.io.EOFException e) {
                break;
            }
            long fp = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
            Class<?> cls = db.getClassByFingerprint(fp);
            if (cls == null) {
                bad++;
                type.put(ev.channel, "NO TYPE");
                count.merge(ev.channel, 1, Integer::sum);
                continue;
            }
            try {
                Object m = cls.getConstructor(byte[].class).newInstance((Object) ev.data);
                first.putIfAbsent(ev.channel, m);
            } catch (Exception e) {
                bad++;
            }
            type.put(ev.channel, cls.getName());
            count.merge(ev.channel, 1, Integer::sum);
        }
        for (String ch : count.keySet())
            System.out.println("channel " + ch + " " + type.get(ch) + " " + count.get(ch));
        for (Map.Entry<String, Object> e : first.entrySet())
            for (Field f : e.getValue().getClass().getFields())
                if (!java.lang.reflect.Modifier.isStatic(f.getModifiers()))
                    System.out.println("field " + e.getKey() + " " + f.getName() + " "
                                       + show(f.get(e.getValue())));
        System.out.println("undecoded " + bad);
        System.exit(bad == 0 ? 0 : 1);
    }

    static String show(Object v) {
        if (v instanceof double[]) return java.util.Arrays.toString((double[]) v);
        if (v instanceof String[]) return java.util.Arrays.toString((String[]) v);
        if (v instanceof short[]) return java.util.Arrays.toString((short[]) v);
        return String.valueOf(v);
    }
}
