// iomd's POST /mcp driven by the official MCP TypeScript SDK's client over
// its Streamable HTTP transport, against a real iomd with bearer tokens:
// the SDK negotiates the protocol, lists the tools (and checks structured
// results against their output schemas), recalls an object the memory
// learned from a real image, and posts an encounter. Raw HTTP checks the
// JSON-RPC errors and the limits applied before the body is read.
//
// Run by tests/mcp/run.sh (IOMD, IOM_SOURCE_DIR, IOM_MCP_CLIENT_DIR).
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createInterface } from 'node:readline';
import { after, before, test } from 'node:test';

// The SDK lives in the npm cache folder under build/, not next to this file.
const sdk = createRequire(join(process.env.IOM_MCP_CLIENT_DIR, 'package.json'));
const { Client } = sdk('@modelcontextprotocol/sdk/client/index.js');
const { StreamableHTTPClientTransport } =
    sdk('@modelcontextprotocol/sdk/client/streamableHttp.js');
const { LATEST_PROTOCOL_VERSION } = sdk('@modelcontextprotocol/sdk/types.js');

const ROBOT = 'robot-secret-1';
const VIEWER = 'viewer-secret-1';
const LATCH = [{ op: 'open-door', outcome: 'failed' },
               { op: 'release-latch', outcome: 'succeeded' },
               { op: 'open-door', outcome: 'succeeded' }];

function png(name) {
  return readFileSync(join(process.env.IOM_SOURCE_DIR, 'tests/data/coil', name))
      .toString('base64');
}

let daemon;
let dataDir;
let base;

async function startIomd() {
  dataDir = mkdtempSync(join(tmpdir(), 'iom-mcp-'));
  daemon = spawn(process.env.IOMD,
                 ['--listen', '127.0.0.1:0', '--data-dir', dataDir,
                  '--log-level', 'warn', '--max-body-mb', '1'],
                 { env: { ...process.env,
                          IOM_TOKENS: `robot:write:${ROBOT},viewer:read:${VIEWER}` },
                   stdio: ['ignore', 'pipe', 'inherit'] });
  const lines = createInterface({ input: daemon.stdout });
  for await (const line of lines) {
    const m = /^iomd: listening on port (\d+)/.exec(line);
    if (m) {
      daemon.stdout.resume();  // keep draining
      return `http://127.0.0.1:${m[1]}`;
    }
  }
  throw new Error('iomd exited before listening');
}

async function rest(path, body, token = ROBOT) {
  const res = await fetch(base + path, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json',
               Authorization: `Bearer ${token}` },
    body: JSON.stringify(body) });
  return { status: res.status, body: await res.json() };
}

async function connect(token) {
  const client = new Client({ name: 'iom-mcp-test', version: '1.0.0' });
  const headers = token ? { Authorization: `Bearer ${token}` } : {};
  const transport = new StreamableHTTPClientTransport(new URL(base + '/mcp'),
                                                      { requestInit: { headers } });
  await client.connect(transport);
  return { client, transport };
}

// Connected, with the tool list fetched: from then on the SDK checks every
// tool's structuredContent against the tool's outputSchema.
async function connectValidating(token) {
  const connection = await connect(token);
  await connection.client.listTools();
  return connection;
}

// One raw JSON-RPC POST, as a hand-written agent might send it.
async function rawPost(body, headers = {}) {
  const res = await fetch(base + '/mcp', {
    method: 'POST',
    headers: { 'Content-Type': 'application/json',
               Accept: 'application/json, text/event-stream',
               Authorization: `Bearer ${ROBOT}`, ...headers },
    body });
  const text = await res.text();
  return { status: res.status, text, json: text ? JSON.parse(text) : null };
}

let seeded;  // the encounter that taught the memory obj10's procedure

before(async () => {
  base = await startIomd();
  const taught = await rest('/v1/encounters', {
    task: 'microwave', first_frame: { data: png('obj10__0.png') },
    operations: LATCH, success: true });
  assert.equal(taught.status, 201, JSON.stringify(taught.body));
  seeded = taught.body;
});

after(async () => {
  // Wait for the exit: iomd writes its saved index into the data directory
  // while it shuts down, and removing the directory under it fails.
  if (daemon && daemon.exitCode === null && daemon.signalCode === null) {
    const exited = new Promise((resolve) => daemon.once('exit', resolve));
    daemon.kill('SIGTERM');
    await exited;
  }
  rmSync(dataDir, { recursive: true, force: true });
});

test('the SDK connects and negotiates its newest protocol', async () => {
  const { client, transport } = await connect(ROBOT);
  try {
    assert.equal(client.getServerVersion().name, 'iomd');
    assert.ok(client.getServerCapabilities().tools);
    assert.equal(transport.protocolVersion, LATEST_PROTOCOL_VERSION);
    assert.match(client.getInstructions(), /recall/);
    assert.equal(transport.sessionId, undefined);  // stateless: no session
    await client.ping();
  } finally {
    await client.close();
  }
});

test('tools/list: five tools, each with input and output schemas', async () => {
  const { client } = await connect(ROBOT);
  try {
    const { tools } = await client.listTools();
    assert.deepEqual(tools.map(t => t.name).sort(),
                     ['get_instance', 'list_instances', 'list_tasks',
                      'post_encounter', 'recall']);
    for (const tool of tools) {
      assert.equal(tool.inputSchema.type, 'object', tool.name);
      assert.equal(tool.outputSchema.type, 'object', tool.name);
      assert.ok(tool.description.length > 20, tool.name);
    }
    const recall = tools.find(t => t.name === 'recall');
    assert.deepEqual(recall.inputSchema.required, ['task']);
  } finally {
    await client.close();
  }
});

test('recall on the seeded memory, then post_encounter', async () => {
  const { client } = await connectValidating(ROBOT);
  try {
    // The microwave seen 10 degrees further round: recognised.
    const hit = await client.callTool({
      name: 'recall',
      arguments: { task: 'microwave', image: png('obj10__10.png'),
                   robot_id: 'mcp-agent' } });
    assert.ok(!hit.isError, JSON.stringify(hit.content));
    const r = hit.structuredContent;
    assert.equal(r.hit, true, r.reason);
    assert.equal(r.kind, 'recalled');
    assert.equal(r.instance_id, seeded.instance_id);
    assert.deepEqual(r.procedure, ['release-latch', 'open-door']);
    assert.deepEqual(JSON.parse(hit.content[0].text), r);

    const posted = await client.callTool({
      name: 'post_encounter',
      arguments: { task: 'microwave', recall_id: r.recall_id, success: true,
                   idempotency_key: 'mcp-episode-1',
                   operations: [{ op: 'release-latch', outcome: 'succeeded' },
                                { op: 'open-door', outcome: 'succeeded' }] } });
    assert.ok(!posted.isError, JSON.stringify(posted.content));
    const e = posted.structuredContent;
    // Filed under the recalled instance; the recalled procedure worked, so
    // nothing new is learnt (the rule distiller cannot tell the latch from
    // two successes) and the stored procedure stays.
    assert.equal(e.instance_id, seeded.instance_id);
    assert.equal(e.distillation, 'skipped', JSON.stringify(e));
    assert.equal(e.procedure, null);
    assert.equal(e.replayed, false);

    const again = await client.callTool({
      name: 'post_encounter',
      arguments: { task: 'microwave', recall_id: r.recall_id, success: true,
                   idempotency_key: 'mcp-episode-1',
                   operations: [{ op: 'release-latch', outcome: 'succeeded' },
                                { op: 'open-door', outcome: 'succeeded' }] } });
    assert.equal(again.structuredContent.replayed, true);
    assert.equal(again.structuredContent.encounter_id, e.encounter_id);

    const inst = await client.callTool({
      name: 'get_instance', arguments: { instance_id: seeded.instance_id } });
    assert.equal(inst.structuredContent.encounters, 2);
    assert.deepEqual(inst.structuredContent.procedures.microwave.procedure,
                     ['release-latch', 'open-door']);
    const page = await client.callTool({
      name: 'list_instances', arguments: { task: 'microwave' } });
    assert.ok(page.structuredContent.data.some(
        i => i.instance_id === seeded.instance_id));
    const tasks = await client.callTool({ name: 'list_tasks', arguments: {} });
    assert.ok(tasks.structuredContent.data.some(t => t.name === 'microwave'));
  } finally {
    await client.close();
  }
});

test('try once then optimal by instance key; tool errors are isError results', async () => {
  const { client } = await connectValidating(ROBOT);
  try {
    // Try once (a miss: the probe), learn, then optimal: all through MCP.
    const miss = await client.callTool({
      name: 'recall', arguments: { task: 'microwave', object_key: 'asset-77' } });
    assert.equal(miss.structuredContent.hit, false);
    assert.equal(miss.structuredContent.kind, 'probe');
    assert.deepEqual(miss.structuredContent.procedure, ['open-door']);
    const learnt = await client.callTool({
      name: 'post_encounter',
      arguments: { task: 'microwave', recall_id: miss.structuredContent.recall_id,
                   object_key: 'asset-77', operations: LATCH, success: true } });
    assert.equal(learnt.structuredContent.distillation, 'done');
    assert.deepEqual(learnt.structuredContent.procedure,
                     ['release-latch', 'open-door']);
    const hit = await client.callTool({
      name: 'recall', arguments: { task: 'microwave', object_key: 'asset-77' } });
    assert.equal(hit.structuredContent.hit, true);
    assert.equal(hit.structuredContent.instance_id,
                 learnt.structuredContent.instance_id);
    assert.deepEqual(hit.structuredContent.procedure,
                     ['release-latch', 'open-door']);

    const bad = await client.callTool({
      name: 'recall', arguments: { task: 'microwave', image: 'bm90IGFu' } });
    assert.equal(bad.isError, true);
    assert.equal(JSON.parse(bad.content[0].text).error.code,
                 'unsupported_media_type');
    const missing = await client.callTool({
      name: 'get_instance', arguments: { instance_id: 424242 } });
    assert.equal(missing.isError, true);
    assert.equal(JSON.parse(missing.content[0].text).error.code, 'not_found');
    await assert.rejects(client.callTool({ name: 'fly', arguments: {} }),
                         err => err.code === -32602);
  } finally {
    await client.close();
  }
});

test('scopes: a read token reads but may not recall; no token is 401', async () => {
  const { client } = await connect(VIEWER);
  try {
    assert.equal((await client.listTools()).tools.length, 5);
    const refused = await client.callTool({
      name: 'recall', arguments: { task: 'door', object_key: 'k' } });
    assert.equal(refused.isError, true);
    assert.equal(JSON.parse(refused.content[0].text).error.code,
                 'permission_denied');
  } finally {
    await client.close();
  }
  await assert.rejects(connect(null), err => err.code === 401);
  await assert.rejects(connect('not-a-token'), err => err.code === 401);
});

test('bad JSON-RPC gets JSON-RPC errors, never a 500', async () => {
  const cases = [
    ['{"jsonrpc": "2.0", "id": 1, "method": ', 400, -32700],
    ['[{"jsonrpc": "2.0", "id": 1, "method": "ping"}]', 400, -32600],
    ['{"jsonrpc": "1.0", "id": 1, "method": "ping"}', 400, -32600],
    ['{"jsonrpc": "2.0", "id": 2, "method": "resources/list"}', 200, -32601],
    ['{"jsonrpc": "2.0", "id": 3, "method": "tools/call", "params": {}}', 200, -32602],
  ];
  for (const [body, status, code] of cases) {
    const res = await rawPost(body);
    assert.equal(res.status, status, body);
    assert.equal(res.json.jsonrpc, '2.0', body);
    assert.equal(res.json.error.code, code, body);
  }
  const note = await rawPost('{"jsonrpc": "2.0", "method": "notifications/initialized"}');
  assert.equal(note.status, 202);
  assert.equal(note.text, '');
  const version = await rawPost('{"jsonrpc": "2.0", "id": 4, "method": "ping"}',
                                { 'MCP-Protocol-Version': '1999-01-01' });
  assert.equal(version.status, 400);
  const origin = await rawPost('{"jsonrpc": "2.0", "id": 5, "method": "ping"}',
                               { Origin: 'http://evil.example' });
  assert.equal(origin.status, 403);
  const get = await fetch(base + '/mcp', {
    headers: { Accept: 'text/event-stream', Authorization: `Bearer ${ROBOT}` } });
  assert.equal(get.status, 405);
  await get.body?.cancel();
});

test('the REST limits apply before the body is read', async () => {
  // Over --max-body-mb 1: refused from the headers with the REST error.
  const big = JSON.stringify({ jsonrpc: '2.0', id: 1, method: 'tools/call',
                               params: { name: 'recall', arguments: {
                                 task: 'microwave', image: 'A'.repeat(2 << 20) } } });
  const res = await rawPost(big);
  assert.equal(res.status, 413);
  assert.equal(res.json.error.code, 'payload_too_large');
  const unauth = await rawPost('{"jsonrpc": "2.0", "id": 1, "method": "ping"}',
                               { Authorization: 'Bearer nope' });
  assert.equal(unauth.status, 401);
});
