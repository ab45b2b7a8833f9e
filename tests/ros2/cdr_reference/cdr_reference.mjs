// Independent ROS 2 CDR (XCDR1, little endian) reference encoder/decoder for the C++ tests: it shares
// no code with our DDS layer, so agreement between the two is evidence that our bytes are right.
//
//   node cdr_reference.mjs encode TYPE IN.json OUT.cdr
//   node cdr_reference.mjs decode TYPE IN.cdr OUT.json
//   node cdr_reference.mjs types
//
// JSON representation: field names exactly as in the definitions below; nested messages are objects,
// arrays are JSON arrays (uint8[] data as an array of numbers). On encode, any uint8[] field X may
// instead be given as a hex string in a sibling key X_hex (e.g. an Image's "data_hex": "00ff10"),
// which keeps big images readable. Decode always writes plain arrays. Missing fields encode as their
// default (0, "", false, or the .msg default). NaN/Infinity decode to null and -0.0 to 0 (JSON has
// neither); int64/uint64 are not supported by this JSON form (no such field in these types).
// Strings are length-prefixed and NUL-terminated (the length counts the NUL), per XCDR1.
// Output .cdr files start with the encapsulation header 00 01 00 00 (CDR_LE, no options).
import { readFileSync, writeFileSync } from "node:fs";
import { pathToFileURL } from "node:url";
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

// Jazzy layouts, written by hand (not taken from any installed ROS) so the check stays independent.
// builtin_interfaces/msg/Time is not listed: the parser maps it to its primitive "time", which is the
// same bytes (int32 sec, uint32 nanosec, 4-byte aligned).
const SUB = {
  "std_msgs/msg/Header": "builtin_interfaces/msg/Time stamp\nstring frame_id",
  "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z",
  "geometry_msgs/msg/Twist": "geometry_msgs/msg/Vector3 linear\ngeometry_msgs/msg/Vector3 angular",
  "geometry_msgs/msg/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
  "geometry_msgs/msg/Transform":
    "geometry_msgs/msg/Vector3 translation\ngeometry_msgs/msg/Quaternion rotation",
  "geometry_msgs/msg/TransformStamped":
    "std_msgs/msg/Header header\nstring child_frame_id\ngeometry_msgs/msg/Transform transform",
  "sensor_msgs/msg/RegionOfInterest":
    "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify",
  "rmw_dds_common/msg/Gid": "uint8[16] data", // Jazzy: 16 bytes (was 24 before Iron)
  "rmw_dds_common/msg/NodeEntitiesInfo":
    "string<=256 node_namespace\nstring<=256 node_name\n" +
    "rmw_dds_common/msg/Gid[] reader_gid_seq\nrmw_dds_common/msg/Gid[] writer_gid_seq",
};
const ROOT = {
  "geometry_msgs/msg/TwistStamped": "std_msgs/msg/Header header\ngeometry_msgs/msg/Twist twist",
  "sensor_msgs/msg/Image":
    "std_msgs/msg/Header header\nuint32 height\nuint32 width\nstring encoding\n" +
    "uint8 is_bigendian\nuint32 step\nuint8[] data",
  "sensor_msgs/msg/CameraInfo":
    "std_msgs/msg/Header header\nuint32 height\nuint32 width\nstring distortion_model\n" +
    "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n" +
    "sensor_msgs/msg/RegionOfInterest roi",
  "std_msgs/msg/String": "string data",
  "std_msgs/msg/Float64": "float64 data",
  // Empty: rosidl adds "uint8 structure_needs_at_least_one_member", which the library writes as 0.
  "std_srvs/srv/Trigger_Request": "",
  "std_srvs/srv/Trigger_Response": "bool success\nstring message",
  "tf2_msgs/msg/TFMessage": "geometry_msgs/msg/TransformStamped[] transforms",
  "rmw_dds_common/msg/ParticipantEntitiesInfo":
    "rmw_dds_common/msg/Gid gid\nrmw_dds_common/msg/NodeEntitiesInfo[] node_entities_info_seq",
};
export const TYPES = Object.keys(ROOT);

// Only the sub-definitions actually used are appended: the parser drops a definition whose fields
// equal an earlier one's (the unnamed root included), so unrelated blocks could shadow the root.
function fullText(type) {
  const seen = [];
  const visit = (text) => {
    for (const line of text.split("\n")) {
      const t = line.split(" ")[0].replace(/\[.*$/, "");
      if (t in SUB && !seen.includes(t)) { seen.push(t); visit(SUB[t]); }
    }
  };
  visit(ROOT[type]);
  return [ROOT[type], ...seen.map((t) => `MSG: ${t}\n${SUB[t]}`)].join("\n" + "=".repeat(80) + "\n");
}

const cache = new Map();
function codec(type) {
  if (!(type in ROOT)) throw new Error(`unknown TYPE ${type}; one of: ${TYPES.join(", ")}`);
  if (!cache.has(type)) {
    const defs = parse(fullText(type), { ros2: true });
    const byName = new Map(defs.map((d) => [d.name, d.definitions]));
    cache.set(type, { defs, byName, writer: new MessageWriter(defs), reader: new MessageReader(defs) });
  }
  return cache.get(type);
}

// Turns X_hex into X, and rejects over-long bounded strings (the library itself does not check bounds,
// and a test that relied on an over-long string would pass here but fail against a real ROS node).
function fromJson(fields, obj, byName, path) {
  if (obj == null || typeof obj !== "object") return obj;
  const out = { ...obj };
  for (const f of fields) {
    if (f.isConstant) continue;
    const hex = out[`${f.name}_hex`];
    if (typeof hex === "string" && f.isArray && (f.type === "uint8" || f.type === "int8")) {
      if (!/^([0-9a-fA-F]{2})*$/.test(hex)) throw new Error(`${path}${f.name}_hex: not hex`);
      out[f.name] = Uint8Array.from(Buffer.from(hex, "hex"));
      delete out[`${f.name}_hex`];
    }
    const v = out[f.name];
    if (f.upperBound != null && typeof v === "string" && Buffer.byteLength(v) > f.upperBound)
      throw new Error(`${path}${f.name}: longer than its bound ${f.upperBound}`);
    if (f.isComplex && v != null) {
      const sub = byName.get(f.type);
      out[f.name] = f.isArray
        ? v.map((e, i) => fromJson(sub, e, byName, `${path}${f.name}[${i}].`))
        : fromJson(sub, v, byName, `${path}${f.name}.`);
    }
  }
  return out;
}

/** JSON-shaped object -> Uint8Array with the 4-byte encapsulation header. */
export function encode(type, msg) {
  const c = codec(type);
  const root = c.defs.find((d) => d.name == null).definitions;
  return c.writer.writeMessage(fromJson(root, msg, c.byName, ""));
}

/** Bytes (header included) -> plain object; typed arrays are left as they are (see toJson). */
export function decode(type, bytes) {
  if (bytes.length < 4 || bytes[0] !== 0 || bytes[1] > 1)
    throw new Error(`not plain CDR: header ${Buffer.from(bytes.subarray(0, 4)).toString("hex")}`);
  const c = codec(type);
  const msg = c.reader.readMessage(bytes);
  // Anything after the message but alignment padding (zeros, under 8: XCDR1 aligns to 8 at most)
  // means the bytes do not fit this definition.
  const rest = bytes.subarray(c.reader.lastReadByteLength());
  if (rest.length > 7 || rest.some((b) => b !== 0))
    throw new Error(`${rest.length} unexpected trailing byte(s) after a ${type}`);
  return msg;
}

export const toJson = (msg) =>
  JSON.stringify(msg, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v), 1) + "\n";

if (import.meta.url === pathToFileURL(process.argv[1] ?? "").href) {
  const [cmd, type, input, output] = process.argv.slice(2);
  try {
    if (cmd === "types") console.log(TYPES.join("\n"));
    else if (cmd === "encode" && output)
      writeFileSync(output, encode(type, JSON.parse(readFileSync(input, "utf8"))));
    else if (cmd === "decode" && output)
      writeFileSync(output, toJson(decode(type, new Uint8Array(readFileSync(input)))));
    else {
      console.error("usage: node cdr_reference.mjs encode|decode TYPE IN OUT | types");
      process.exit(2);
    }
  } catch (e) {
    console.error(`cdr_reference: ${cmd} ${type}: ${e.message}`);
    process.exit(1);
  }
}
