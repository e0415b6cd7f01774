#!/usr/bin/env node
// Checks an MCAP file with readers we did not write: @mcap/core (the MCAP reference reader)
// parses it twice, once as a stream (every record and CRC, in file order) and once through the
// summary (McapIndexedReader: footer, summary CRC, chunk and message indexes, as a viewer seeks),
// and protobufjs decodes every Protobuf message with the schema embedded in the file (a
// FileDescriptorSet). Prints one JSON object; exits 1 on any problem.
//
//   node check.js FILE.mcap [--expect-topic T]... [--expect-schema S]...
"use strict";

const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const fzstd = require("fzstd");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

const decompressHandlers = {
  zstd: (data, size) => fzstd.decompress(data, new Uint8Array(Number(size))),
};

function fail(message) {
  console.log(JSON.stringify({ ok: false, error: message }));
  process.exit(1);
}

async function main() {
  const args = process.argv.slice(2);
  if (args.length < 1 || args[0] === "--help") {
    console.log("usage: node check.js FILE.mcap [--expect-topic T]... [--expect-schema S]...");
    process.exit(args.length < 1 ? 2 : 0);
  }
  const path = args[0];
  const expectTopics = [];
  const expectSchemas = [];
  for (let i = 1; i < args.length; i += 2) {
    if (args[i] === "--expect-topic") expectTopics.push(args[i + 1]);
    else if (args[i] === "--expect-schema") expectSchemas.push(args[i + 1]);
    else fail(`unknown option ${args[i]}`);
  }
  const bytes = new Uint8Array(fs.readFileSync(path));

  // 1. Stream reader: every record in order, chunk CRCs and the data-section CRC validated.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map();
  const channels = new Map();
  const types = new Map();
  const streamCounts = {};
  let streamMessages = 0;
  let sawFooter = false;
  let decoded = 0;
  const samples = {};
  for (let record; (record = stream.nextRecord()); ) {
    if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") channels.set(record.id, record);
    else if (record.type === "Footer") sawFooter = true;
    else if (record.type === "Message") {
      const channel = channels.get(record.channelId);
      if (!channel) fail(`message on unknown channel ${record.channelId}`);
      streamMessages++;
      streamCounts[channel.topic] = (streamCounts[channel.topic] || 0) + 1;
      if (channel.messageEncoding === "protobuf") {
        let type = types.get(channel.id);
        if (!type) {
          const schema = schemas.get(channel.schemaId);
          if (!schema || schema.encoding !== "protobuf") fail(`channel ${channel.topic}: no protobuf schema`);
          const set = descriptor.FileDescriptorSet.decode(schema.data);
          const root = protobuf.Root.fromDescriptor(set);
          type = root.lookupType(schema.name);  // throws if the set lacks the message or an import
          types.set(channel.id, type);
        }
        const message = type.decode(record.data);  // throws on a malformed message
        decoded++;
        if (!(channel.topic in samples)) samples[channel.topic] = type.toObject(message, { longs: String });
      } else if (channel.messageEncoding === "json") {
        JSON.parse(new TextDecoder().decode(record.data));
        decoded++;
      }
    }
  }
  if (!stream.done()) fail(`stream reader stopped early (${stream.bytesRemaining()} bytes left)`);
  if (!sawFooter) fail("no footer");

  // 2. Indexed reader: what a viewer does to seek.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  let indexedMessages = 0;
  let lastTime = -1n;
  let ordered = true;
  for await (const m of indexed.readMessages()) {
    indexedMessages++;
    if (m.logTime < lastTime) ordered = false;
    lastTime = m.logTime;
  }
  const stats = indexed.statistics;
  if (!stats) fail("no statistics record");
  if (BigInt(indexedMessages) !== stats.messageCount || indexedMessages !== streamMessages) {
    fail(`message counts disagree: indexed ${indexedMessages}, stream ${streamMessages}, statistics ${stats.messageCount}`);
  }
  if (!ordered) fail("indexed reader returned messages out of log-time order");
  const topics = [...indexed.channelsById.values()].map((c) => c.topic);
  const schemaNames = [...indexed.schemasById.values()].map((s) => s.name);
  for (const t of expectTopics) if (!topics.includes(t)) fail(`missing topic ${t}`);
  for (const s of expectSchemas) if (!schemaNames.includes(s)) fail(`missing schema ${s}`);
  for (const t of expectTopics) if (!streamCounts[t]) fail(`topic ${t} has no messages`);
  console.log(
    JSON.stringify({
      ok: true,
      library: indexed.header.library,
      messages: indexedMessages,
      decoded,
      chunks: indexed.chunkIndexes.length,
      topics: streamCounts,
      schemas: schemaNames,
      samples,
    }),
  );
}

main().catch((e) => fail(String(e && e.stack ? e.stack : e)));
