// A small MAVLink 2 vehicle on UDP for Perch's tests, speaking through node-mavlink (an
// implementation Perch shares nothing with). It answers a ground station's HEARTBEAT, runs the
// vehicle's side of the mission upload protocol (a mission is committed only when every item has
// arrived, so a failed upload leaves the previous one), records offboard setpoints, and drops or
// duplicates a share of the packets in both directions. It prints its port on the first line,
// and writes what it received as JSON when it has heard nothing for --idle-ms.
//
//   node vehicle.js --record out.json [--port 0] [--loss 0.2] [--duplicate 0.1] [--seed 7]
//                   [--previous-items 3] [--reject TYPE] [--ignore-count] [--idle-ms 3000]
'use strict';
const dgram = require('dgram');
const fs = require('fs');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

function options(argv) {
  const o = { port: 0, loss: 0, duplicate: 0, seed: 1, previousItems: 0, reject: -1, ignoreCount: false, idleMs: 3000, record: '' };
  for (let i = 2; i < argv.length; ++i) {
    const key = argv[i], value = argv[i + 1];
    if (key === '--port') o.port = Number(value), ++i;
    else if (key === '--loss') o.loss = Number(value), ++i;
    else if (key === '--duplicate') o.duplicate = Number(value), ++i;
    else if (key === '--seed') o.seed = Number(value), ++i;
    else if (key === '--previous-items') o.previousItems = Number(value), ++i;
    else if (key === '--reject') o.reject = Number(value), ++i;
    else if (key === '--ignore-count') o.ignoreCount = true;
    else if (key === '--idle-ms') o.idleMs = Number(value), ++i;
    else if (key === '--record') o.record = value, ++i;
    else throw new Error('vehicle.js: unknown argument ' + key);
  }
  if (!o.record) throw new Error('vehicle.js: --record FILE is required');
  return o;
}

const opt = options(process.argv);
// A small deterministic generator (mulberry32), so a seed repeats the same losses.
let state = opt.seed >>> 0;
function random() {
  state = (state + 0x6D2B79F5) >>> 0;
  let t = state;
  t = Math.imul(t ^ (t >>> 15), t | 1);
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
}

const SYSTEM = 1, COMPONENT = 1;
const protocol = new MavLinkProtocolV2(SYSTEM, COMPONENT);
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const socket = dgram.createSocket('udp4');
let gcs = null;  // where the ground station speaks from
let sequence = 0;
let idleTimer = null;

function item(seq, command, x, y, z) {
  return { seq, command, frame: 6, x, y, z, param1: 0, param2: 0, param3: 0, param4: 0, autocontinue: 1 };
}
const record = {
  mission: [], previous_mission: [], setpoints: [], uploads_started: 0, acks_sent: [], cancelled_by_gcs: 0,
  received: 0, dropped_in: 0, dropped_out: 0, duplicated: 0, heartbeats_from_gcs: 0, crc_errors: 0,
};
for (let i = 0; i < opt.previousItems; ++i) record.mission.push(item(i, 16, 470000000 + i, 80000000, 10));
record.previous_mission = record.mission.slice();
let upload = null;  // { count, items, expected, done }

function send(message) {
  if (!gcs) return;
  const bytes = protocol.serialize(message, sequence++ & 0xFF);
  if (random() < opt.loss) { record.dropped_out++; return; }
  socket.send(bytes, gcs.port, gcs.address);
  if (random() < opt.duplicate) { record.duplicated++; socket.send(bytes, gcs.port, gcs.address); }
}

function heartbeat() {
  const hb = new minimal.Heartbeat();
  hb.type = minimal.MavType.QUADROTOR;
  hb.autopilot = minimal.MavAutopilot.PX4;
  hb.baseMode = 0;
  hb.customMode = 0;
  hb.systemStatus = minimal.MavState.STANDBY;
  hb.mavlinkVersion = 3;
  send(hb);
}

function request(seq) {
  const r = new common.MissionRequestInt();
  r.seq = seq;
  r.targetSystem = gcs.system;
  r.targetComponent = gcs.component;
  r.missionType = 0;
  send(r);
}

function ack(type) {
  const a = new common.MissionAck();
  a.targetSystem = gcs.system;
  a.targetComponent = gcs.component;
  a.type = type;
  a.missionType = 0;
  record.acks_sent.push(type);
  send(a);
}

// The vehicle's own re-request while an upload is under way (the protocol lets either side retry).
let rerequest = null;
function armRerequest() {
  clearTimeout(rerequest);
  rerequest = setTimeout(() => {
    if (upload && !upload.done) { request(upload.expected); armRerequest(); }
  }, 400);
}

function handle(name, data, header) {
  if (name === 'HEARTBEAT') {
    if (data.type === minimal.MavType.GCS) {
      record.heartbeats_from_gcs++;
      gcs.system = header.sysid;
      gcs.component = header.compid;
      heartbeat();
    }
  } else if (name === 'MISSION_COUNT') {
    if (opt.ignoreCount) return;
    if (upload && !upload.done && upload.count === data.count && upload.expected > 0) { request(upload.expected); return; }
    record.uploads_started++;
    upload = { count: data.count, items: [], expected: 0, done: false };
    if (opt.reject >= 0) { ack(opt.reject); upload = null; return; }
    request(0);
    armRerequest();
  } else if (name === 'MISSION_ITEM_INT') {
    if (!upload) return;
    if (upload.done) { if (data.seq === upload.count - 1) ack(0); return; }  // our ACK was lost
    if (data.seq !== upload.expected) { request(upload.expected); armRerequest(); return; }
    upload.items.push({ seq: data.seq, command: data.command, frame: data.frame, x: data.x, y: data.y, z: data.z,
                        param1: data.param1, param2: data.param2, param3: data.param3, param4: data.param4,
                        autocontinue: data.autocontinue });
    upload.expected++;
    if (upload.expected === upload.count) {
      upload.done = true;
      clearTimeout(rerequest);
      record.mission = upload.items;  // committed whole, never in part
      ack(0);
    } else {
      request(upload.expected);
      armRerequest();
    }
  } else if (name === 'MISSION_ACK') {
    // The ground station gave up: drop the partial upload, keep the previous mission.
    if (upload && !upload.done) { record.cancelled_by_gcs++; upload = null; clearTimeout(rerequest); }
  } else if (name === 'SET_POSITION_TARGET_LOCAL_NED') {
    record.setpoints.push({ time_boot_ms: data.timeBootMs, x: data.x, y: data.y, z: data.z, vx: data.vx, vy: data.vy,
                            vz: data.vz, yaw: data.yaw, type_mask: data.typeMask, coordinate_frame: data.coordinateFrame,
                            target_system: data.targetSystem, target_component: data.targetComponent });
  }
}

function finish() {
  fs.writeFileSync(opt.record + '.tmp', JSON.stringify(record, null, 1));
  fs.renameSync(opt.record + '.tmp', opt.record);
  socket.close();
  process.exit(0);
}

function touch() {
  clearTimeout(idleTimer);
  idleTimer = setTimeout(finish, opt.idleMs);
}

const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { record.crc_errors++; } });
const parser = splitter.pipe(new MavLinkPacketParser());
parser.on('data', packet => {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  handle(clazz.MSG_NAME, packet.protocol.data(packet.payload, clazz), packet.header);
});

socket.on('message', (bytes, from) => {
  touch();
  record.received++;
  if (!gcs || gcs.address !== from.address || gcs.port !== from.port) gcs = { address: from.address, port: from.port, system: 255, component: 190 };
  if (random() < opt.loss) { record.dropped_in++; return; }
  splitter.write(bytes);
});
socket.bind(opt.port, '127.0.0.1', () => {
  process.stdout.write(String(socket.address().port) + '\n');
  touch();
  setInterval(() => { if (gcs) heartbeat(); }, 1000);
});
