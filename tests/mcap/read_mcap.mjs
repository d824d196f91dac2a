// Reads a run.mcap with @mcap/core (a reader swarmform did not write) and prints what it
// decoded, for tests/mcap/mcap_check.py to compare with agents.csv.
//
//   node tests/mcap/read_mcap.mjs RUN.mcap             one JSON document (below)
//   node tests/mcap/read_mcap.mjs RUN.mcap --poses     agents' poses as CSV (t,agent,x,y[,z],theta)
//   node tests/mcap/read_mcap.mjs RUN.mcap --partial   a file whose writer was killed, too
//
// The file is read twice: record by record with McapStreamReader (magic, every record,
// DataEnd, summary, footer and closing magic: done() is true only for a complete file),
// and through McapIndexedReader, which starts from the footer, checks the summary CRC and
// reads the summary section (schemas, channels, statistics). --partial accepts a file that
// ends before its footer (the recording of a killed coordinator: no DataEnd, summary or
// footer) as long as it ends at a record boundary; such a file is read by the stream
// reader only, and the document's summary is null. The JSON document:
//   complete: the stream reader reached the closing magic (done())
//   bytes_remaining: bytes after the last whole record (0 unless a record was cut)
//   header: {profile, library}
//   schemas: [{id, name, encoding, fields | foxglove_schema_matches}]
//   channels: [{id, topic, schema, message_encoding, messages, sequences_consecutive}]
//   summary: the indexed reader's {schemas, channels, statistics}
//   agents, leaders: the decoded /swarm/agents and /swarm/leaders messages, each with
//     log_time and publish_time (ns)
//   scene: per foxglove.SceneUpdate topic, [{log_time, entities: [{id, frame_id,
//     timestamp_ns, lifetime_ns, arrows, cubes, spheres, lines}]}]
// Numbers print as JavaScript's shortest round-trip form, so they parse back to the very
// doubles the file holds.

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import * as foxgloveSchemas from "@foxglove/schemas/jsonschema.js";
import { createReadStream } from "node:fs";
import { open } from "node:fs/promises";
import { isDeepStrictEqual } from "node:util";

function fail(message) {
  process.stderr.write(`read_mcap.mjs: ${message}\n`);
  process.exit(1);
}

function ns(value) {
  if (value > BigInt(Number.MAX_SAFE_INTEGER)) fail(`time ${value} ns does not fit a double`);
  return Number(value);
}

const args = process.argv.slice(2);
const path = args.find((a) => !a.startsWith("--"));
if (!path) fail("usage: read_mcap.mjs RUN.mcap [--poses] [--partial]");
const posesOnly = args.includes("--poses");
const partial = args.includes("--partial");

const decoder = new TextDecoder("utf-8", { fatal: true });
const schemas = new Map();
const channels = new Map();
const out = {
  complete: false,
  bytes_remaining: 0,
  header: null,
  schemas: [],
  channels: [],
  agents: [],
  leaders: [],
  scene: {},
  summary: null,
};

function onRecord(record) {
  switch (record.type) {
    case "Header":
      out.header = { profile: record.profile, library: record.library };
      break;
    case "Schema": {
      if (schemas.has(record.id)) break;  // repeated in the summary
      const text = decoder.decode(record.data);
      const schema = JSON.parse(text);
      const entry = { id: record.id, name: record.name, encoding: record.encoding };
      if (record.name.startsWith("foxglove.")) {
        const official = foxgloveSchemas[record.name.slice("foxglove.".length)];
        entry.foxglove_schema_matches = official !== undefined && isDeepStrictEqual(schema, official);
      } else {
        entry.fields = Object.keys(schema.properties ?? {});
      }
      schemas.set(record.id, entry);
      out.schemas.push(entry);
      break;
    }
    case "Channel": {
      if (channels.has(record.id)) break;
      const entry = {
        id: record.id,
        topic: record.topic,
        schema: schemas.get(record.schemaId)?.name ?? null,
        message_encoding: record.messageEncoding,
        messages: 0,
        sequences_consecutive: true,
      };
      channels.set(record.id, entry);
      out.channels.push(entry);
      break;
    }
    case "Message": {
      const channel = channels.get(record.channelId);
      if (!channel) fail(`message on channel ${record.channelId} before its Channel record`);
      if (record.sequence !== channel.messages) channel.sequences_consecutive = false;
      channel.messages += 1;
      const data = JSON.parse(decoder.decode(record.data));
      const times = { log_time: ns(record.logTime), publish_time: ns(record.publishTime) };
      if (channel.topic === "/swarm/agents") {
        out.agents.push({ ...times, ...data });
      } else if (channel.topic === "/swarm/leaders") {
        out.leaders.push({ ...times, ...data });
      } else if (channel.schema === "foxglove.SceneUpdate") {
        (out.scene[channel.topic] ??= []).push({
          ...times,
          entities: data.entities.map((e) => ({
            id: e.id,
            frame_id: e.frame_id,
            timestamp_ns: e.timestamp.sec * 1e9 + e.timestamp.nsec,
            lifetime_ns: e.lifetime.sec * 1e9 + e.lifetime.nsec,
            arrows: e.arrows,
            cubes: e.cubes,
            spheres: e.spheres,
            lines: e.lines,
          })),
        });
      }
      break;
    }
    default:
      break;
  }
}

const stream = new McapStreamReader();
for await (const chunk of createReadStream(path, { highWaterMark: 1 << 20 })) {
  stream.append(chunk);
  for (let record; (record = stream.nextRecord()); ) onRecord(record);
}
out.complete = stream.done();
out.bytes_remaining = out.complete ? 0 : stream.bytesRemaining();
if (!out.complete && !partial) fail(`${path}: the file ends before its footer and closing magic`);
if (out.bytes_remaining !== 0) fail(`${path}: ${out.bytes_remaining} bytes of a cut record at the end`);

// The indexed reader needs the summary and footer: a complete file only.
if (out.complete) {
  const handle = await open(path, "r");
  try {
    const size = BigInt((await handle.stat()).size);
    const readable = {
      size: async () => size,
      read: async (offset, length) => {
        const buffer = new Uint8Array(Number(length));
        const { bytesRead } = await handle.read(buffer, 0, buffer.length, Number(offset));
        if (bytesRead !== buffer.length) throw new Error(`short read at ${offset}`);
        return buffer;
      },
    };
    const indexed = await McapIndexedReader.Initialize({ readable });
    const statistics = indexed.statistics;
    out.summary = {
      schemas: [...indexed.schemasById.values()].map((s) => ({ id: s.id, name: s.name })),
      channels: [...indexed.channelsById.values()].map((c) => ({ id: c.id, topic: c.topic })),
      statistics: statistics && {
        message_count: ns(statistics.messageCount),
        schema_count: statistics.schemaCount,
        channel_count: statistics.channelCount,
        message_start_time: ns(statistics.messageStartTime),
        message_end_time: ns(statistics.messageEndTime),
        channel_message_counts: Object.fromEntries(
          [...statistics.channelMessageCounts].map(([id, n]) => [id, ns(n)]),
        ),
      },
    };
  } finally {
    await handle.close();
  }
}

if (posesOnly) {
  const threeD = out.agents.length > 0 && "z" in out.agents[0];
  const lines = [threeD ? "t,agent,x,y,z,theta" : "t,agent,x,y,theta"];
  for (const a of out.agents) {
    lines.push((threeD ? [a.t, a.agent, a.x, a.y, a.z, a.theta] : [a.t, a.agent, a.x, a.y, a.theta]).join(","));
  }
  process.stdout.write(lines.join("\n") + "\n");
} else {
  process.stdout.write(JSON.stringify(out) + "\n");
}
