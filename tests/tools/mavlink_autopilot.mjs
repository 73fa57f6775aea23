// A stand-in for an autopilot's MAVLink UDP port, written with node-mavlink (pinned in
// package-lock.json) so that what the ground station is sent and answers is read and written by
// an implementation that is not ours: it listens on a free loopback port (written to PORT_FILE),
// keeps every byte it receives (in BYTES_FILE, for mavlink_read.mjs), and once it has heard
// from the station sends it, ten times a second, a HEARTBEAT of a quadrotor's autopilot and a
// TIMESYNC request, as PX4 does. On SIGTERM it prints what it sent and how many of its requests
// came back answered (tc1 set, ts1 one of its own), as JSON, and exits.
//   node mavlink_autopilot.mjs PORT_FILE BYTES_FILE [SYSTEM_ID]
import { createSocket } from "node:dgram";
import { appendFileSync, writeFileSync } from "node:fs";
import { Readable } from "node:stream";
import { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } from "node-mavlink";

const [portFile, bytesFile, system = "1"] = process.argv.slice(2);
const protocol = new MavLinkProtocolV2(Number(system), 1);
writeFileSync(bytesFile, Buffer.alloc(0));
const socket = createSocket("udp4");
const asked = new Set();
let station = null, seq = 0, heartbeats = 0, requests = 0, answered = 0;

const parser = new MavLinkPacketParser();
const splitter = new MavLinkPacketSplitter();
splitter.pipe(parser);
parser.on("data", (packet) => {
  if (packet.header.msgid !== common.TimeSync.MSG_ID) return;
  const ts = packet.protocol.data(packet.payload, common.TimeSync);
  if (ts.tc1 !== 0n && asked.delete(ts.ts1.toString())) ++answered;
});

socket.on("message", (msg, from) => {
  station = from;
  appendFileSync(bytesFile, msg);
  splitter.write(msg);
});

function send(message) {
  if (!station) return;
  socket.send(protocol.serialize(message, seq++ & 255), station.port, station.address);
}

const timer = setInterval(() => {
  if (!station) return;
  const hb = new minimal.Heartbeat();
  hb.type = minimal.MavType.QUADROTOR;
  hb.autopilot = minimal.MavAutopilot.PX4;
  hb.systemStatus = minimal.MavState.ACTIVE;
  hb.mavlinkVersion = 3;
  send(hb);
  ++heartbeats;
  const ts = new common.TimeSync();
  ts.tc1 = 0n;
  ts.ts1 = process.hrtime.bigint();
  asked.add(ts.ts1.toString());
  send(ts);
  ++requests;
}, 100);

process.on("SIGTERM", () => {
  clearInterval(timer);
  console.log(JSON.stringify({ heartbeats, requests, answered }));
  socket.close();
  process.exit(0);
});

socket.bind(0, "127.0.0.1", () => writeFileSync(portFile, `${socket.address().port}\n`));
