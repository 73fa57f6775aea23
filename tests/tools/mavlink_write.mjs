// MAVLink 2 frames written by node-mavlink (pinned in package-lock.json; its message classes
// generated from MAVLink's own XML definitions), for tests that need an autopilot's stream that
// our encoder did not write. The file names a JSON list of messages, each
// {"sysid": N, "compid": N, "name": "ATTITUDE_QUATERNION", "fields": {"time_boot_ms": ...}}
// with the fields by their names in the XML (64-bit ones as numbers or strings); the frames,
// one after another, are printed as hex.
//   node mavlink_write.mjs MESSAGES.json
import { readFileSync } from "node:fs";
import { MavLinkProtocolV2, minimal, common } from "node-mavlink";

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const byName = Object.fromEntries(Object.values(REGISTRY).map((c) => [c.MSG_NAME, c]));
const messages = JSON.parse(readFileSync(process.argv[process.argv.length - 1], "utf8"));
const frames = [];
messages.forEach((m, seq) => {
  const clazz = byName[m.name];
  if (!clazz) throw new Error(`no message ${m.name}`);
  const message = new clazz();
  for (const f of clazz.FIELDS) {
    if (!(f.source in m.fields)) continue;
    const v = m.fields[f.source];
    message[f.name] = f.type.includes("int64") ? BigInt(v) : v;
  }
  frames.push(new MavLinkProtocolV2(m.sysid, m.compid).serialize(message, seq & 255));
});
process.stdout.write(Buffer.concat(frames).toString("hex"));
