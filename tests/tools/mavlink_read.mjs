// What node-mavlink (pinned in package-lock.json; its message classes are generated from
// MAVLink's own XML definitions) makes of a file of MAVLink frames: its splitter finds the
// frames and checks each one's CRC with the message's CRC_EXTRA from those definitions, its
// parser reads the header, and the message's class reads the fields. Printed as one JSON
// object: each frame's header and fields (64-bit integers as strings), and the splitter's
// counts; with a signing key (64 hex digits) before the file, each signed frame's link id,
// timestamp and whether its signature matches the key. A frame whose CRC the splitter rejects
// makes it exit 1.
import { readFileSync } from "node:fs";
import { Readable } from "node:stream";
import { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } from "node-mavlink";

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const bytes = readFileSync(process.argv[process.argv.length - 1]);
const key = process.argv.length > 3 ? Buffer.from(process.argv[2], "hex") : null;
let crcErrors = 0;
const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => ++crcErrors });
const frames = [];
await new Promise((resolve, reject) => {
  Readable.from([bytes])
    .pipe(splitter)
    .pipe(new MavLinkPacketParser())
    .on("data", (packet) => {
      const clazz = REGISTRY[packet.header.msgid];
      const frame = {
        magic: packet.header.magic,
        msgid: packet.header.msgid,
        seq: packet.header.seq,
        sysid: packet.header.sysid,
        compid: packet.header.compid,
        payloadLength: packet.header.payloadLength,
        incompatibilityFlags: packet.header.incompatibilityFlags,
                fields: null,
      };
      if (packet.signature) {
        frame.linkId = packet.signature.linkId;
        frame.timestamp = packet.signature.timestamp;
        frame.signatureMatches = key ? packet.signature.matches(key) : null;
      }
      if (clazz) {
        const data = packet.protocol.data(packet.payload, clazz);
        frame.name = clazz.MSG_NAME;
        frame.fields = {};
        for (const f of clazz.FIELDS) {
          const v = data[f.name];
          frame.fields[f.source] = typeof v === "bigint" ? v.toString() : Array.isArray(v) ? [...v] : v;
        }
      }
      frames.push(frame);
    })
    .on("end", resolve)
    .on("error", reject);
});
console.log(JSON.stringify({
  frames,
  valid: splitter.validPackages,
  invalid: splitter.invalidPackages,
  unknown: splitter.unknownPackagesCount,
  crcErrors,
}));
if (crcErrors > 0) process.exit(1);
