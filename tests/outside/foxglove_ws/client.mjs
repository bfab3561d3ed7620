// An outside client of facetrack's bridge, with the libraries Foxglove uses: @foxglove/ws-protocol's
// FoxgloveClient over the `ws` WebSocket, @foxglove/omgidl-parser for each channel's advertised
// schema, @foxglove/omgidl-serialization for the CDR. Nothing of facetrack's.
//
//   node client.mjs URL SECONDS count     subscribe to every channel and count what arrives (a
//                                          viewer's network load, without decoding: the benches)
//   node client.mjs URL SECONDS read      subscribe to every channel; print a line per message:
//                                          the topic, a tab, its fields flattened in order as a
//                                          JSON array (64-bit integers as strings, booleans 0/1)
//   node client.mjs URL SECONDS publish   try to advertise a channel and send on it; print the
//                                          server's status messages
//   node client.mjs URL SECONDS garbage|big|flood   send what is not the protocol, a 2 MB frame,
//                                          or 10,000 subscribe requests; print how it ended
//   node client.mjs URL SECONDS stall     subscribe to everything, then never read
// Prints "capabilities: ..." from serverInfo and, at the end, "client: N messages" to stderr.
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const { FoxgloveClient } = wsProtocol;

const [url, seconds, mode] = [process.argv[2], Number(process.argv[3]), process.argv[4] || "read"];
const log = (line) => process.stderr.write(line + "\n");

function flatten(value, out) {
  if (typeof value === "bigint") out.push(value.toString());
  else if (typeof value === "boolean") out.push(value ? 1 : 0);
  else if (typeof value === "number" || typeof value === "string") out.push(value);
  else if (Array.isArray(value) || ArrayBuffer.isView(value)) for (const v of value) flatten(v, out);
  else for (const key of Object.keys(value)) flatten(value[key], out);
  return out;
}

if (mode === "read" || mode === "publish" || mode === "count") {
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const readers = new Map();  // subscription id -> { topic, reader }
  let messages = 0;
  client.on("serverInfo", (info) => log("capabilities: [" + info.capabilities.join(",") + "]"));
  client.on("status", (s) => log("status " + s.level + ": " + s.message));
  client.on("error", (e) => log("error: " + e));
  client.on("close", (e) => log("closed " + e.code));
  client.on("advertise", (channels) => {
    log("advertised: " + channels.length);
    if (mode === "publish") {
      const id = client.advertise({ topic: channels[0].topic, encoding: "cdr", schemaName: channels[0].schemaName });
      client.sendMessage(id, new Uint8Array([0, 1, 0, 0, 1, 2, 3, 4]));
      return;
    }
    for (const c of channels) {
      // The bridge's own JSON channel; every topic of the robot is CDR with its IDL.
      if (c.encoding === "json") {
        const text = new TextDecoder();
        readers.set(client.subscribe(c.id), { topic: c.topic, reader: { readMessage: (b) => JSON.parse(text.decode(b)) } });
        continue;
      }
      if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl") throw new Error(c.topic + ": " + c.encoding);
      const reader = new MessageReader(c.schemaName, parseIDL(c.schema));
      readers.set(client.subscribe(c.id), { topic: c.topic, reader });
    }
  });
  client.on("message", ({ subscriptionId, data }) => {
    if (mode === "count") {
      ++messages;
      return;
    }
    const r = readers.get(subscriptionId);
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    process.stdout.write(r.topic + "\t" + JSON.stringify(flatten(r.reader.readMessage(bytes), [])) + "\n");
    ++messages;
  });
  setTimeout(() => {
    log("client: " + messages + " messages");
    client.close();
    process.exit(0);
  }, seconds * 1000);
} else {
  const ws = new WebSocket(url, ["foxglove.websocket.v1"], { maxPayload: 64 << 20 });
  let received = 0;
  ws.on("message", (data, binary) => {
    ++received;
    if (!binary && mode === "stall") {
      const m = JSON.parse(data.toString());
      if (m.op === "advertise") {
        ws.send(JSON.stringify({ op: "subscribe", subscriptions: m.channels.map((c) => ({ id: c.id, channelId: c.id })) }));
        setTimeout(() => ws._socket.pause(), 200);  // from here on, nothing is read
      }
    }
  });
  ws.on("open", () => {
    if (mode === "garbage") ws.send("\u0000not json at all{{{");
    if (mode === "big") ws.send(Buffer.alloc(2 << 20, 0x41).toString());
    if (mode === "flood")
      for (let k = 0; k < 10000; k++) ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: k, channelId: 1 }] }));
  });
  ws.on("close", (code, reason) => {
    log("closed " + code + " " + reason.toString());
    process.exit(0);
  });
  ws.on("error", (e) => log("error: " + e.message));
  setTimeout(() => {
    log("still open after " + seconds + " s; " + received + " messages");
    process.exit(0);
  }, seconds * 1000);
}
