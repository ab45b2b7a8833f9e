// Checks this reference codec against bytes written by the real ROS 2 Jazzy stack, so that the
// C++ tests can trust it:  node check_fixtures.mjs FIXTURE_DIR   (e.g. /work/shared/fixtures/ros2)
// Each FILE.cdr is decoded and compared with cases.json (images by their pixel rule), then re-encoded
// and compared byte for byte, modulo trailing zero padding. Service fixtures hold the body only
// (no rmw_cyclonedds_cpp request header), which is exactly what encode/decode handle.
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";
import { decode, encode } from "./cdr_reference.mjs";

const dir = process.argv[2];
if (!dir) { console.error("usage: node check_fixtures.mjs FIXTURE_DIR"); process.exit(2); }
let cases;
try {
  cases = JSON.parse(readFileSync(join(dir, "cases.json"), "utf8"));
} catch (e) {
  console.error(`cdr_reference: cannot read ${join(dir, "cases.json")}: ${e.message}`);
  process.exit(1);
}
const META = new Set(["type", "dds_type", "pixels", "note"]);

// cases.json writes a Vector3 as [x, y, z]; an array against an object compares with its values.
// Floats compare exactly: both sides are the same doubles printed shortest-round-trip.
function diff(want, got, path, out) {
  if (Array.isArray(want)) {
    const g = ArrayBuffer.isView(got) || Array.isArray(got) ? Array.from(got) : got && Object.values(got);
    if (g?.length !== want.length) return out.push(`${path}: length ${g?.length} != ${want.length}`);
    want.forEach((w, i) => diff(w, g[i], `${path}[${i}]`, out));
  } else if (want !== null && typeof want === "object") {
    for (const k of Object.keys(want)) if (!META.has(k)) diff(want[k], got?.[k], `${path}.${k}`, out);
  } else if (!Object.is(want, got)) {
    out.push(`${path}: ${JSON.stringify(got)} != ${JSON.stringify(want)}`);
  }
}

// The pixel rules of cases.json's "pixels" sentences, as code (little endian, is_bigendian 0).
const PIXELS = {
  bgr8: { bytes: 3, read: (v, o) => [v.getUint8(o), v.getUint8(o + 1), v.getUint8(o + 2)],
    want: (r, c) => [10 * r + c, 100 + c, 200 - r] },
  "32FC1": { bytes: 4, read: (v, o) => v.getFloat32(o, true),
    want: (r, c) => (r === 1 && c === 2 ? NaN : 0.5 + 0.1 * r + 0.01 * c) },
  "16UC1": { bytes: 2, read: (v, o) => v.getUint16(o, true),
    want: (r, c) => (r === 0 && c === 1 ? 0 : 500 + 10 * r + c) },
};
function checkPixels(m, out) {
  const rule = PIXELS[m.encoding];
  if (!rule) return out.push(`no pixel rule for encoding ${m.encoding}`);
  if (m.step !== m.width * rule.bytes) out.push(`step ${m.step} != width*${rule.bytes}`);
  if (m.data.length !== m.height * m.step) return out.push(`data length ${m.data.length} != height*step`);
  const view = new DataView(m.data.buffer, m.data.byteOffset, m.data.byteLength);
  for (let r = 0; r < m.height; r++)
    for (let c = 0; c < m.width; c++) {
      const got = [rule.read(view, r * m.step + c * rule.bytes)].flat();
      const want = [rule.want(r, c)].flat();
      // float32 pixels were computed in some precision on the C++ side: compare to float32 resolution.
      const ok = want.every((w, i) => (Number.isNaN(w) ? Number.isNaN(got[i]) : Math.abs(w - got[i]) < 1e-6));
      if (!ok) out.push(`pixel (${r},${c}) = ${got} != ${want}`);
    }
}

// Equal modulo trailing padding: same first two header bytes (the options bytes may carry a padding
// count on the wire), bodies equal over the shorter length, the longer one's tail all zeros.
function sameBytes(a, b) {
  if (a[0] !== b[0] || a[1] !== b[1]) return "encapsulation header differs";
  const n = Math.min(a.length, b.length);
  for (let i = 4; i < n; i++) if (a[i] !== b[i]) return `byte ${i}: ${b[i]} != fixture's ${a[i]}`;
  if ([...a.subarray(n), ...b.subarray(n)].some((x) => x !== 0)) return "non-zero tail";
  return null;
}

let passed = 0;
const failures = [];
const files = readdirSync(dir).filter((f) => f.endsWith(".cdr")).sort();
for (const f of Object.keys(cases)) {
  if (f.endsWith(".cdr") && !files.includes(f)) failures.push(`${f}: in cases.json but missing`);
}
for (const f of files) {
  const want = cases[f];
  const out = [];
  try {
    if (!want?.type) throw new Error("no cases.json entry with a type");
    const bytes = new Uint8Array(readFileSync(join(dir, f)));
    const msg = decode(want.type, bytes);
    diff(want, msg, "", out);
    if (want.type === "sensor_msgs/msg/Image") checkPixels(msg, out);
    const why = sameBytes(bytes, encode(want.type, msg));
    if (why) out.push(`re-encoded: ${why}`);
  } catch (e) {
    out.push(e.message);
  }
  if (!out.length) passed++;
  else failures.push(`${f}: ${out.slice(0, 5).join("; ")}${out.length > 5 ? ` (+${out.length - 5} more)` : ""}`);
}
for (const m of failures) console.error(`FAIL ${m}`);
console.log(`cdr_reference: ${passed} passed, ${failures.length} failed`);
process.exit(failures.length ? 1 : 0);
