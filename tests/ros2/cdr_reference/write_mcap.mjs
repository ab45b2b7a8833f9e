// An MCAP writer independent of ours (@mcap/core, Foxglove's reference implementation) for the rosbag2 replay
// tests: `node write_mcap.mjs IN.json OUT.mcap [MODE]`, IN a JSON list of {topic, type, log_time, cdr_hex}
// (log_time in nanoseconds, a number or a decimal string), written as rosbag2's MCAP storage plugin does (profile
// "ros2", schema encoding "ros2msg", message encoding "cdr"). MODE: "chunked" (default: 64 KiB chunks, no
// compression), "unchunked" (messages outside chunks), "lz4" or "zstd" (chunks compressed by Debian's lz4 / zstd
// command, exit status 3 where it is missing).
import { execFileSync } from "node:child_process";
import { readFileSync, writeFileSync } from "node:fs";
import { McapWriter, TempBuffer } from "@mcap/core";

const [input, output, mode = "chunked"] = process.argv.slice(2);
if (!input || !output || !["chunked", "unchunked", "lz4", "zstd"].includes(mode)) {
  console.error("usage: write_mcap.mjs IN.json OUT.mcap [chunked|unchunked|lz4|zstd]");
  process.exit(2);
}

let compressChunk;
if (mode === "lz4" || mode === "zstd") {
  try {
    execFileSync(mode, ["--version"], { stdio: "ignore" });
  } catch {
    console.error(`write_mcap: the ${mode} command is missing`);
    process.exit(3);
  }
  compressChunk = (data) => ({
    compression: mode,
    compressedData: new Uint8Array(execFileSync(mode, ["-q", "-c"], { input: data, maxBuffer: 1 << 30 })),
  });
}

const messages = JSON.parse(readFileSync(input, "utf8"));
const buffer = new TempBuffer();
const writer = new McapWriter({
  writable: buffer,
  useChunks: mode !== "unchunked",
  chunkSize: 64 * 1024,
  compressChunk,
});
await writer.start({ profile: "ros2", library: "write_mcap.mjs (@mcap/core)" });
const schemas = new Map(), channels = new Map(), sequences = new Map();
for (const m of messages) {
  if (!schemas.has(m.type))
    schemas.set(m.type, await writer.registerSchema({ name: m.type, encoding: "ros2msg", data: new Uint8Array() }));
  if (!channels.has(m.topic)) {
    channels.set(m.topic, await writer.registerChannel({
      topic: m.topic,
      messageEncoding: "cdr",
      schemaId: schemas.get(m.type),
      metadata: new Map([["offered_qos_profiles", ""]]),
    }));
    sequences.set(m.topic, 0);
  }
  const sequence = sequences.get(m.topic) + 1;
  sequences.set(m.topic, sequence);
  const time = BigInt(m.log_time);
  await writer.addMessage({
    channelId: channels.get(m.topic),
    sequence,
    logTime: time,
    publishTime: time,
    data: new Uint8Array(Buffer.from(m.cdr_hex, "hex")),
  });
}
await writer.end();
writeFileSync(output, buffer.get());
