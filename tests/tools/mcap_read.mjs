// What the official MCAP reader (@mcap/core, pinned in package-lock.json) makes of a file:
// every record through its stream reader (CRCs checked), then the file through its indexed
// reader (the summary, the chunk indexes and every message by time), printed as one JSON
// object for the test to compare with what it wrote. Any error of either reader exits 1, and
// so does a data section whose CRC is not the one the official writer would have written (of
// every byte before the Data End record; neither reader checks it).
import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { readFileSync } from "node:fs";

const bytes = readFileSync(process.argv[2]);

const stream = new McapStreamReader({ includeChunks: true, validateCrcs: true });
stream.append(bytes);
const records = {};
for (let r; (r = stream.nextRecord()); ) records[r.type] = (records[r.type] ?? 0) + 1;
if (!stream.done()) throw new Error(`stream reader stopped with ${stream.bytesRemaining()} bytes left`);

const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  },
});
if (reader.dataSectionCrc !== crc32(bytes.subarray(0, Number(reader.dataEndOffset)))) {
  throw new Error(`data section CRC ${reader.dataSectionCrc} is not that of its bytes`);
}
const schemas = {};
for (const s of reader.schemasById.values()) {
  const parsed = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(s.data));
  schemas[s.name] = { encoding: s.encoding, title: parsed.title };
}
const topics = {};
for (const c of reader.channelsById.values()) {
  topics[c.topic] = { schema: reader.schemasById.get(c.schemaId)?.name, encoding: c.messageEncoding, messages: [] };
}
let previous = -1n;
for await (const m of reader.readMessages()) {
  if (m.logTime < previous) throw new Error("messages out of time order");
  previous = m.logTime;
  const message = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(m.data));
  if (typeof message.data === "string") message.data = Buffer.from(message.data, "base64").toString("hex");
  topics[reader.channelsById.get(m.channelId).topic].messages.push({
    log_time: m.logTime.toString(),
    publish_time: m.publishTime.toString(),
    sequence: m.sequence,
    message,
  });
}
const st = reader.statistics;
console.log(
  JSON.stringify({
    records,
    schemas,
    topics,
    chunks: reader.chunkIndexes.length,
    statistics: st && {
      messages: Number(st.messageCount),
      schemas: st.schemaCount,
      channels: st.channelCount,
      chunks: st.chunkCount,
      start: st.messageStartTime.toString(),
      end: st.messageEndTime.toString(),
    },
  }),
);
