#!/usr/bin/env node
// Watches a swarmtrack live view with a client we did not write: the Foxglove WebSocket protocol's
// reference client (@foxglove/ws-protocol, over the `ws` package), which parses every server
// message. It subscribes to some of the advertised channels, decodes every messageData frame with
// the advertised schema (base64 FileDescriptorSet -> protobufjs), checks the decoded values, and at
// the end compares the advertised channels and schemas with the MCAP file the same run wrote.
// Prints one JSON object; exits 1 on any problem.
//
//   node live-check.js --url ws://127.0.0.1:PORT --vehicles N [--mcap FILE] [--subscribe TOPIC]...
//                      [--deadline-s S]
//   node live-check.js --url ws://... --stall   (subscribes to everything and never reads again)
//
// With --compare-messages (and --mcap FILE: a replay of that file, `swarmtrack replay FILE
// --foxglove`), every subscribed channel's frames must be the file's messages on that channel, in
// order and unaltered: the same log times, the same bytes and the same values decoded (the frame
// with the advertised schema, the file's message with the file's schema), from the first frame to
// the file's last message (a channel subscribed after the replay started misses the messages before
// its subscription, counted in `before_subscription`; nothing may be missing after the first frame).
"use strict";

const fs = require("fs");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

function fail(message, extra) {
  console.log(JSON.stringify({ ok: false, error: message, ...(extra || {}) }));
  process.exit(1);
}

function parseArgs(argv) {
  const a = { url: "", vehicles: 0, mcap: "", subscribe: [], deadlineS: 120, stall: false, compare: false };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const v = () => {
      if (i + 1 >= argv.length) fail(`${k} needs a value`);
      return argv[++i];
    };
    if (k === "--url") a.url = v();
    else if (k === "--vehicles") a.vehicles = Number(v());
    else if (k === "--mcap") a.mcap = v();
    else if (k === "--subscribe") a.subscribe.push(v());
    else if (k === "--deadline-s") a.deadlineS = Number(v());
    else if (k === "--stall") a.stall = true;
    else if (k === "--compare-messages") a.compare = true;
    else fail(`unknown option ${k}`);
  }
  if (!a.url) fail("--url is required");
  if (!a.stall && !(a.vehicles > 0)) fail("--vehicles N (> 0) is required");
  if (a.compare && !a.mcap) fail("--compare-messages needs --mcap FILE");
  if (a.subscribe.length === 0) {
    a.subscribe = ["/scene", "/tf", "/swarmtrack/ground_truth", "/swarmtrack/target_estimate", "/metrics", "/log"];
  }
  return a;
}

// The MCAP file's channels as {topic: {encoding, schemaName, schemaEncoding, schema(base64)}},
// and (with `messages`) every message per topic in file order: {logTime, data}.
function mcapChannels(path, messages) {
  const { McapStreamReader } = require("@mcap/core");
  const fzstd = require("fzstd");
  const stream = new McapStreamReader({
    decompressHandlers: { zstd: (d, size) => fzstd.decompress(d, new Uint8Array(Number(size))) },
    validateCrcs: true,
  });
  stream.append(new Uint8Array(fs.readFileSync(path)));
  const schemas = new Map();
  const topicOf = new Map();
  const out = {};
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Schema") schemas.set(r.id, r);
    else if (r.type === "Message" && messages) {
      const t = topicOf.get(r.channelId);
      if (!messages[t]) messages[t] = [];
      messages[t].push({ logTime: r.logTime, data: Buffer.from(r.data) });
    } else if (r.type === "Channel") {
      topicOf.set(r.id, r.topic);
      const s = schemas.get(r.schemaId);
      out[r.topic] = {
        encoding: r.messageEncoding,
        schemaName: s ? s.name : "",
        schemaEncoding: s ? s.encoding : "",
        schema: s ? Buffer.from(s.data).toString("base64") : "",
      };
    }
  }
  return out;
}

// Creates the socket and the reference client together: the client must own the socket's handlers
// before the first frame arrives (serverInfo comes in the same read as the handshake). A refused
// connection is retried until the deadline (a server under load may accept late). Resolves with
// {ws, client} once open; `attach(client, ws)` registers the caller's handlers first.
function connectWithRetry(url, deadline, attach) {
  return new Promise((resolve, reject) => {
    const attempt = () => {
      const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
      const client = new FoxgloveClient({ ws });
      let opened = false;
      ws.on("error", (e) => {
        if (opened) return;
        ws.removeAllListeners("close");
        if (Date.now() > deadline) reject(new Error(`cannot connect to ${url}: ${e.message}`));
        else setTimeout(attempt, 100);
      });
      ws.once("open", () => {
        opened = true;
        resolve({ ws, client });
      });
      attach(client, ws);
    };
    attempt();
  });
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const deadline = Date.now() + args.deadlineS * 1000;
  const problems = [];
  let serverInfo = null;
  const channels = new Map(); // id -> channel
  const subs = new Map(); // subscription id -> {channel, type, count, lastTime, samples}
  const statuses = [];
  let times = 0;
  let lastServerTime = -1n;
  let firstMessageAt = 0;
  let lastMessageAt = 0;
  let messages = 0;
  let bytes = 0;
  let bogusSubscription = false;
  const truthSteps = [];
  const metricSteps = [];
  let sceneChecked = 0;
  const estimateSenders = new Set();

  let closed = null;
  let onClosed = null;
  const attach = (client, ws) => {
    let wasOpen = false;
    client.on("open", () => {
      wasOpen = true;
    });
    client.on("close", (event) => {
      if (!wasOpen) return; // a refused attempt, retried
      closed = { code: event.code, reason: String(event.reason) };
      if (onClosed) onClosed();
    });
    // Before the first open an error is a refused attempt, which connectWithRetry retries until its
    // deadline (a recorder started by launch listens after launch printed the URL; late under ASan).
    client.on("error", (e) => {
      if (wasOpen) problems.push(`client error: ${e && e.message ? e.message : e}`);
    });
    client.on("serverInfo", (info) => {
      serverInfo = info;
    });
    client.on("status", (s) => statuses.push(s));
    client.on("time", (t) => {
      times++;
      if (t.timestamp < lastServerTime) problems.push(`time went back: ${t.timestamp} < ${lastServerTime}`);
      lastServerTime = t.timestamp;
    });
    client.on("advertise", (list) => {
      if (!serverInfo) problems.push("advertise before serverInfo");
      for (const c of list) channels.set(c.id, c);
      if (args.stall) {
        for (const c of list) client.subscribe(c.id);
        ws._socket.pause(); // stop reading: the server's queue for us fills up
        return;
      }
      for (const c of list) {
        if (!args.subscribe.includes(c.topic)) continue;
        if (c.encoding !== "protobuf" || c.schemaEncoding !== "protobuf") {
          problems.push(`${c.topic}: encoding ${c.encoding}/${c.schemaEncoding}, expected protobuf/protobuf`);
          continue;
        }
        let type;
        try {
          const set = descriptor.FileDescriptorSet.decode(Buffer.from(c.schema, "base64"));
          type = protobuf.Root.fromDescriptor(set).lookupType(c.schemaName);
        } catch (e) {
          problems.push(`${c.topic}: advertised schema ${c.schemaName} does not load: ${e.message}`);
          continue;
        }
        const id = client.subscribe(c.id);
        subs.set(id, { channel: c, type, count: 0, lastTime: -1n, frames: [] });
      }
      if (!bogusSubscription) {
        // A bad request gets an error status and the connection stays usable.
        bogusSubscription = true;
        ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 9999, channelId: 65000 }] }));
      }
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const now = Date.now();
      if (!firstMessageAt) firstMessageAt = now;
      lastMessageAt = now;
      messages++;
      bytes += data.byteLength;
      const s = subs.get(subscriptionId);
      if (!s) {
        problems.push(`message for subscription ${subscriptionId} we never made`);
        return;
      }
      s.count++;
      if (args.compare) s.frames.push({ timestamp, data: Buffer.from(data.buffer, data.byteOffset, data.byteLength) });
      if (timestamp < s.lastTime) problems.push(`${s.channel.topic}: receive time went back`);
      s.lastTime = timestamp;
      let m;
      try {
        m = s.type.toObject(s.type.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)), {
          longs: Number,
          defaults: true,
        });
      } catch (e) {
        problems.push(`${s.channel.topic}: does not decode as ${s.channel.schemaName}: ${e.message}`);
        return;
      }
      const n = args.vehicles;
      switch (s.channel.topic) {
        case "/swarmtrack/ground_truth": {
          if (m.vehicle_count !== n || m.vehicles.length !== n) problems.push(`ground truth: ${m.vehicles.length} vehicles, expected ${n}`);
          for (const v of m.vehicles) {
            if (!(v.vehicle >= 0 && v.vehicle < n)) problems.push(`ground truth: vehicle id ${v.vehicle} out of [0, ${n})`);
            if (v.position.length !== 3 || !v.position.every(Number.isFinite)) problems.push("ground truth: bad position");
          }
          // The frame's time is the run's log time: the simulation time of the step.
          if (Math.abs(Number(timestamp) - m.sim_time_s * 1e9) > 1e3) problems.push(`ground truth: frame time ${timestamp} != sim time ${m.sim_time_s} s`);
          truthSteps.push(m.step);
          break;
        }
        case "/swarmtrack/target_estimate":
          if (!(m.header.sender >= 0 && m.header.sender < n)) problems.push(`estimate: sender ${m.header.sender} out of range`);
          estimateSenders.add(m.header.sender);
          break;
        case "/metrics":
          metricSteps.push(m.step);
          if (m.vehicle_error_m.length !== n) problems.push(`metrics: ${m.vehicle_error_m.length} vehicle errors, expected ${n}`);
          break;
        case "/scene": {
          const ids = new Set(m.entities.map((e) => e.id));
          for (let i = 0; i < n; i++) if (!ids.has(`vehicle/${i}`) && !ids.has(`drone/${i + 1}`)) problems.push(`scene: no entity vehicle/${i} (or drone/${i + 1})`);
          for (const e of m.entities) {
            if (e.frame_id !== "world") problems.push(`scene: entity ${e.id} in frame '${e.frame_id}'`);
            for (const sp of e.spheres) {
              const p = sp.pose.position;
              if (![p.x, p.y, p.z].every(Number.isFinite)) problems.push(`scene: ${e.id}: non-finite position`);
            }
          }
          sceneChecked++;
          break;
        }
        case "/tf":
          if (m.transforms.length !== n) problems.push(`tf: ${m.transforms.length} transforms, expected ${n}`);
          break;
        case "/log":
          if (typeof m.message !== "string" || m.message.length === 0) problems.push("log: empty line");
          break;
        default:
          break;
      }
    });

  };
  const { ws } = await connectWithRetry(args.url, deadline, attach);
  if (ws.protocol !== FoxgloveClient.SUPPORTED_SUBPROTOCOL) fail(`server chose subprotocol '${ws.protocol}'`);

  if (args.stall) {
    // Stay connected, never reading, until the server gives up on us (or the deadline).
    await new Promise((resolve) => {
      onClosed = resolve;
      setTimeout(resolve, args.deadlineS * 1000).unref();
    });
    console.log(JSON.stringify({ ok: true, stalled: true, channels: channels.size }));
    process.exit(0);
  }

  if (!closed) {
    await new Promise((resolve) => {
      onClosed = resolve;
      setTimeout(resolve, Math.max(0, deadline - Date.now())).unref();
    });
  }
  if (!closed) fail("deadline passed before the server ended the run");

  if (!serverInfo) problems.push("no serverInfo");
  else if (!String(serverInfo.name).startsWith("swarmtrack")) problems.push(`serverInfo.name '${serverInfo.name}'`);
  const topics = {};
  for (const s of subs.values()) {
    topics[s.channel.topic] = s.count;
    if (s.count === 0) problems.push(`${s.channel.topic}: subscribed but no message arrived`);
  }
  for (const t of args.subscribe) if (!(t in topics)) problems.push(`${t}: not advertised`);
  const increasing = (xs) => xs.every((x, i) => i === 0 || x > xs[i - 1]);
  if (!increasing(truthSteps)) problems.push("ground truth steps not increasing");
  if (!increasing(metricSteps)) problems.push("metrics steps not increasing");
  if (times === 0) problems.push("no time messages");
  if (!statuses.some((s) => s.level === 2 && /unknown channel 65000/.test(s.message))) {
    problems.push(`the bad subscription got no error status (statuses: ${JSON.stringify(statuses)})`);
  }
  // One source for the file and the live view: the same channels with the same schemas.
  let sameAsFile = null;
  const fileMessages = args.compare ? {} : null;
  const compared = {};
  if (args.mcap) {
    const file = mcapChannels(args.mcap, fileMessages);
    const live = {};
    for (const c of channels.values()) {
      live[c.topic] = {
        encoding: c.encoding,
        schemaName: c.schemaName,
        schemaEncoding: c.schemaEncoding || "",
        schema: c.schema,
      };
    }
    const a = Object.keys(file).sort();
    const b = Object.keys(live).sort();
    if (JSON.stringify(a) !== JSON.stringify(b)) problems.push(`channels differ: file ${a.join(",")} vs live ${b.join(",")}`);
    for (const t of a) {
      if (!(t in live)) continue;
      for (const k of ["encoding", "schemaName", "schemaEncoding", "schema"]) {
        if (file[t][k] !== live[t][k]) problems.push(`${t}: ${k} differs between file and live view`);
      }
    }
    sameAsFile = problems.length === 0 ? a.length : false;
  }
  if (args.compare) {
    // Decoded with the file's own schema (not the advertised one), so equal values mean the live
    // view carried the file's messages, not merely something that decodes.
    const fileChannels = mcapChannels(args.mcap);
    const asJson = (type, bytes) =>
      JSON.stringify(type.toObject(type.decode(new Uint8Array(bytes)), { longs: String, bytes: String, defaults: true }));
    for (const s of subs.values()) {
      const t = s.channel.topic;
      const want = fileMessages[t] || [];
      const got = s.frames;
      const fc = fileChannels[t];
      const fileType = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(Buffer.from(fc.schema, "base64"))).lookupType(fc.schemaName);
      const skip = want.length - got.length;
      const c = { file: want.length, received: got.length, before_subscription: skip, equal: 0 };
      compared[t] = c;
      if (got.length === 0) continue; // reported above
      if (skip < 0) {
        problems.push(`${t}: ${got.length} frames, the file has ${want.length} messages`);
        continue;
      }
      for (let i = 0; i < got.length; i++) {
        const f = want[skip + i];
        const g = got[i];
        if (g.timestamp !== f.logTime) {
          problems.push(`${t}: frame ${i}: time ${g.timestamp} != the file's message ${skip + i}: ${f.logTime} (lost, reordered or extra frames)`);
          break;
        }
        if (!g.data.equals(f.data)) {
          problems.push(`${t}: frame ${i}: bytes differ from the file's message ${skip + i}`);
          break;
        }
        if (asJson(s.type, g.data) !== asJson(fileType, f.data)) {
          problems.push(`${t}: frame ${i}: decoded values differ from the file's message ${skip + i}`);
          break;
        }
        c.equal++;
      }
    }
  }
  const seconds = lastMessageAt > firstMessageAt ? (lastMessageAt - firstMessageAt) / 1000 : 0;
  const result = {
    ok: problems.length === 0,
    server: serverInfo && serverInfo.name,
    close: closed,
    channels_advertised: channels.size,
    topics,
    messages,
    bytes,
    time_messages: times,
    messages_per_s: seconds > 0 ? Math.round(messages / seconds) : null,
    steps_seen: truthSteps.length,
    estimate_senders: [...estimateSenders].sort((x, y) => x - y),
    scenes_checked: sceneChecked,
    same_channels_as_file: sameAsFile,
    compared_with_file: args.compare ? compared : undefined,
    problems: problems.slice(0, 20),
  };
  console.log(JSON.stringify(result));
  process.exit(result.ok ? 0 : 1);
}

main().catch((e) => fail(String(e && e.stack ? e.stack : e)));
