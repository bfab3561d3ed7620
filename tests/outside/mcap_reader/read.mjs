// Reads a facetrack MCAP file with the libraries Foxglove uses (@mcap/core to read the records,
// @foxglove/omgidl-parser for the schema's IDL, @foxglove/omgidl-serialization for the CDR) and
// prints one line per message: the topic, a tab, and the message's fields flattened in order as
// a JSON array (64-bit integers as strings, booleans as 0/1). Exits 1 on anything it cannot read.
//
//   node read.mjs FILE.mcap
import { readFileSync } from "node:fs";
import { McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const reader = new McapStreamReader({ validateCrcs: true });
reader.append(readFileSync(process.argv[2]));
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
