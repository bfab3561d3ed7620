// Reads a facetrack MCAP file with the libraries Foxglove uses (@mcap/core to read the records,
// @foxglove/omgidl-parser for the schema's IDL, @foxglove/omgidl-serialization for the CDR) and
// prints one line per message: the topic, a tab, and the message's fields flattened in order as
// a JSON array (64-bit integers as strings, booleans as 0/1). Exits 1 on anything it cannot read.
//
//   node read.mjs FILE.mcap             streaming, from the first byte (McapStreamReader)
//   node read.mjs FILE.mcap --indexed   as Foxglove opens a file to seek in it: McapIndexedReader,
//                                       through the footer, summary and chunk indexes, reading
//                                       the messages by time range in 4 slices (zstd and lz4 by
//                                       @mcap/support); prints "statistics: N" and per channel
//                                       "statistics TOPIC: N" to stderr
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const schemas = new Map();
const channels = new Map();
const decoder = new TextDecoder();

function flatten(value, out) {
  if (typeof value === "bigint") out.push(value.toString());
  else if (typeof value === "boolean") out.push(value ? 1 : 0);
  else if (typeof value === "number" || typeof value === "string") out.push(value);
  else if (Array.isArray(value) || ArrayBuffer.isView(value)) for (const v of value) flatten(v, out);
  else for (const key of Object.keys(value)) flatten(value[key], out);
  return out;
}

const bytes = readFileSync(process.argv[2]);

if (process.argv[3] === "--indexed") {
  const indexed = await McapIndexedReader.Initialize({
    readable: {
      size: async () => BigInt(bytes.length),
      read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
    },
    decompressHandlers: await loadDecompressHandlers(),
  });
  const readers = new Map();
  for (const [id, channel] of indexed.channelsById) {
    const schema = indexed.schemasById.get(channel.schemaId);
    readers.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, parseIDL(decoder.decode(schema.data))) });
  }
  const stats = indexed.statistics;
  if (!stats) throw new Error("no statistics record");
  process.stderr.write(`statistics: ${stats.messageCount}\n`);
  for (const [id, n] of stats.channelMessageCounts) process.stderr.write(`statistics ${readers.get(id).topic}: ${n}\n`);
  // Four slices of [start, end], each inclusive of its own end only: every message once.
  const start = stats.messageStartTime, end = stats.messageEndTime;
  const step = (end - start) / 4n + 1n;
  let read = 0;
  for (let k = 0n; k < 4n; k++) {
    const from = k === 0n ? start : start + k * step + 1n, to = start + (k + 1n) * step;
    for await (const m of indexed.readMessages({ startTime: from, endTime: to, validateCrcs: true })) {
      const r = readers.get(m.channelId);
      process.stdout.write(`${r.topic}\t${JSON.stringify(flatten(r.reader.readMessage(m.data), []))}\n`);
      ++read;
    }
  }
  process.stderr.write(`read.mjs: ${read} messages by time range from ${indexed.chunkIndexes.length} chunks\n`);
  process.exit(0);
}

const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers: await loadDecompressHandlers() });
reader.append(bytes);
let messages = 0;
for (let record; (record = reader.nextRecord()); ) {
  if (record.type === "Schema") {
    if (record.encoding !== "omgidl") throw new Error(`schema ${record.name}: encoding ${record.encoding}`);
    schemas.set(record.id, record);
  } else if (record.type === "Channel") {
    const schema = schemas.get(record.schemaId);
    if (record.messageEncoding !== "cdr") throw new Error(`${record.topic}: message encoding ${record.messageEncoding}`);
    const definitions = parseIDL(decoder.decode(schema.data));
    channels.set(record.id, { topic: record.topic, reader: new MessageReader(schema.name, definitions) });
  } else if (record.type === "Message") {
    const channel = channels.get(record.channelId);
    const message = channel.reader.readMessage(record.data);
    process.stdout.write(`${channel.topic}\t${JSON.stringify(flatten(message, []))}\n`);
    ++messages;
  }
}
if (!reader.done()) throw new Error("the file ends before its footer");
process.stderr.write(`read.mjs: ${messages} messages on ${channels.size} channels\n`);
