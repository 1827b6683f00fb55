// The browser half of tests/view/test-view-browser (which sets the environment): drives
// Debian's chromium with puppeteer-core through lxguard view's page and prints one line per
// check, then "view-browser: N passed, N failed".
'use strict';
const { spawn, execFileSync, spawnSync } = require('child_process');
const fs = require('fs');
const path = require('path');
const puppeteer = require('puppeteer-core');

const bin = process.env.LXG_BIN, pcap = process.env.LXG_PCAP, work = process.env.LXG_WORK;
// The config of the whole test (default: none, the project's defaults), for trying other modes.
const baseConfig = process.env.LXG_VIEW_CONFIG || null;
const withConfig = (args) => (baseConfig ? [...args, '--config', baseConfig] : args);
let passed = 0, failed = 0;
const started = [];  // every lxguard view this test started, stopped at the end whatever happens
function check(name, ok, detail) {
  if (ok) { passed++; console.log('ok: ' + name); }
  else { failed++; console.log('FAILED: ' + name + (detail !== undefined ? ' (' + detail + ')' : '')); }
}

// lxguard run's lines for a capture and config, by frame.
function runReports(config) {
  const args = ['run', '--pcap', pcap, '--session-wait-ms', '0'];
  if (config) args.push('--config', config);
  const out = execFileSync(bin, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
  return out.split('\n').filter((l) => l.startsWith('{"frame"')).map((l) => JSON.parse(l));
}

// Starts lxguard view on a free port; resolves with the process, its URL and its stderr so far.
function startView(args) {
  return new Promise((resolve, reject) => {
    const p = spawn(bin, ['view', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
    started.push(p);
    const v = { proc: p, err: '', out: '', url: null, exit: null };
    p.stderr.on('data', (d) => { v.err += d; });
    p.stdout.on('data', (d) => {
      v.out += d;
      const m = /http:\/\/127\.0\.0\.1:(\d+)\//.exec(v.out);
      if (m && !v.url) { v.url = m[0]; v.port = Number(m[1]); resolve(v); }
    });
    p.on('close', (code) => { v.exit = code; if (!v.url) resolve(v); });
    setTimeout(() => reject(new Error('lxguard view did not start: ' + v.err)), 10000);
  });
}

// The lidar's side of a live test: every data payload of a classic pcap (Ethernet, IPv4, UDP:
// 42 header bytes) sent to 127.0.0.1:port, `speed` times faster than recorded.
async function sendPayloads(file, port, speed) {
  const dgram = require('dgram');
  const sock = dgram.createSocket('udp4');
  const b = fs.readFileSync(file);
  const t0 = Date.now();
  let first = null;
  for (let off = 24; off + 16 <= b.length;) {
    const ts = b.readUInt32LE(off) * 1e6 + b.readUInt32LE(off + 4), len = b.readUInt32LE(off + 8);
    const rec = b.subarray(off + 16, off + 16 + len);
    off += 16 + len;
    if (len !== 42 + 1206) continue;
    if (first === null) first = ts;
    const due = (ts - first) / 1000 / speed - (Date.now() - t0);
    if (due > 5) await new Promise((r) => setTimeout(r, due));
    await new Promise((r) => sock.send(rec.subarray(42), port, '127.0.0.1', r));
  }
  sock.close();
}

async function waitFor(page, fn, arg, what) {
  try {
    await page.waitForFunction(fn, { timeout: 20000, polling: 50 }, arg);
    return true;
  } catch (e) {
    console.log('  (timed out waiting for ' + what + ')');
    return false;
  }
}
const shown = (page, f) => waitFor(page, (n) => window.lxg && window.lxg.frame === n && window.lxg.cloud.frame === n &&
                                               window.lxg.status && window.lxg.status.frame === n, f, 'frame ' + f);

async function main() {
  const t0 = Date.now();
  const base = runReports(baseConfig);
  // A frame with objects, after the golden background (frame 5) and a few tracked sweeps.
  // A frame with objects, after the golden background (frame 5) and a few tracked sweeps; with a
  // config that sees none (learned mode on this short capture), the first monitored frame.
  let F = base.findIndex((r, i) => i >= 8 && r.objects.length > 0 && i + 2 < base.length);
  if (F < 0) F = base.findIndex((r, i) => r.state === 'monitor' && i + 2 < base.length);
  check('the capture has a monitored frame for the test', F > 0, F);
  console.log(`info frame ${F}: ${base[F].objects.length} objects, state ${base[F].state}`);

  // Bad command lines: one line naming the problem, exit 2, no server.
  const bad = (args) => spawnSync(bin, ['view', ...args], { encoding: 'utf8', timeout: 10000 });
  let r = bad(['--port', '0']);
  check('no input: exit 2, says what to give', r.status === 2 && /--pcap F or --udp PORT/.test(r.stderr), r.stderr);
  r = bad(['--pcap', path.join(work, 'none.pcap'), '--port', '0']);
  check('a missing capture is named', r.status === 2 && r.stderr.includes('none.pcap'), r.stderr);
  fs.writeFileSync(path.join(work, 'bad.json'), '{"detect": {"treshold": 9}}');
  r = bad(['--pcap', pcap, '--config', path.join(work, 'bad.json'), '--port', '0']);
  check('a bad config file is refused naming the field', r.status === 2 && /detect\.treshold/.test(r.stderr), r.stderr);

  const view = await startView(withConfig(['--pcap', pcap, '--port', '0']));
  check('lxguard view starts and prints its URL', !!view.url, view.err);
  const browser = await puppeteer.launch({
    executablePath: '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox', '--disable-dev-shm-usage', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--window-size=1400,900'],
  });
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height: 900 });
  const external = [];
  page.on('request', (r) => { if (!r.url().startsWith(view.url) && !r.url().startsWith('data:')) external.push(r.url()); });
  const consoleErrors = [];
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  const tLoad = Date.now();
  await page.goto(view.url, { waitUntil: 'load' });
  await waitFor(page, () => window.lxg && window.lxg.ready, null, 'the page');
  const loadMs = Date.now() - tLoad;
  const bytes = await page.evaluate(() => performance.getEntriesByType('resource').concat(performance.getEntriesByType('navigation'))
    .reduce((s, e) => s + (e.transferSize || e.encodedBodySize || 0), 0));
  console.log(`info page load ${loadMs} ms, ${(bytes / 1024).toFixed(0)} KiB downloaded`);
  check('the page loads with no script error', consoleErrors.length === 0, consoleErrors.join('; '));
  check('the page loads nothing from outside the machine', external.length === 0, external.join(' '));
  check('the cloud is drawn with WebGL', await page.evaluate(() => !!document.getElementById('cloud').getContext('webgl2') ||
                                                                   !!document.getElementById('cloud').getContext('webgl')));

  // The timeline, as a person would use it: go to frame F.
  await page.$eval('#timeline', (t, f) => { t.value = f; t.dispatchEvent(new Event('change')); }, F);
  check(`the timeline shows frame ${F}`, await shown(page, F));
  const cloud = await page.evaluate(() => window.lxg.cloud);
  check('the cloud holds the sweep\'s CR points (lxguard run\'s cr_points)', cloud.cr === base[F].cr_points,
        `${cloud.cr} vs ${base[F].cr_points}`);
  check('the cloud also shows the scene around the CR', cloud.total > cloud.cr, `${cloud.total} points`);
  check('foreground points are coloured apart once a model exists', cloud.foreground < cloud.cr &&
        (cloud.foreground > 0) === (base[F].objects.length > 0 || base[F].components > 0), cloud.foreground);
  const inside = await page.evaluate(() => {
    const f = window.lxg.points, c = window.lxg.cr, e = 0.0015;
    for (let i = 0; i < f.length; i += 4) {
      if (f[i + 3] < 1) continue;
      if (f[i] < c.x0 / 1000 - e || f[i] > c.x1 / 1000 + e || f[i + 1] < c.y0 / 1000 - e || f[i + 1] > c.y1 / 1000 + e ||
          f[i + 2] < c.z0 / 1000 - e || f[i + 2] > c.z1 / 1000 + e) return false;
    }
    return true;
  });
  check('every CR point lies inside the CR box', inside);
  const objects = await page.evaluate(() => window.lxg.objects);
  check('the page\'s objects equal lxguard run\'s for that sweep', JSON.stringify(objects) === JSON.stringify(base[F].objects),
        `${objects.length} vs ${base[F].objects.length}`);
  const rows = await page.$$eval('#objects tbody tr', (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)));
  const want = base[F].objects.map((o) => [String(o.id), o.centroid_mm.join(', '), o.size_mm.join(' x '),
                                           o.velocity_mm_s.join(', '), String(o.points)]);
  check('the object table lists them (id, centroid, size, velocity, points)', JSON.stringify(rows) === JSON.stringify(want));
  const state = await page.$eval('#state', (e) => e.textContent);
  const alarm = await page.$eval('#alarm', (e) => e.textContent);
  check('the node state and alarm are shown', state === base[F].state && alarm === (base[F].alarm ? 'ALARM' : 'clear'),
        `${state} ${alarm}`);

  // The stage images are lxguard render's, byte for byte (at the page's scale 1).
  await waitFor(page, () => [...document.querySelectorAll('#stages img')].every((i) => i.complete && i.naturalWidth > 0) &&
                            document.querySelectorAll('#stages img').length > 0, null, 'the stage images');
  const names = await page.$$eval('#stages img', (imgs) => imgs.map((i) => i.alt));
  execFileSync(bin, withConfig(['render', '--pcap', pcap, '--frame', String(F), '--scale', '1', '--out', path.join(work, 'render')]));
  let same = names.length === (base[F].background.range_gate ? 8 : 7);  // 0-all-points with a range gate
  for (const n of names) {
    const served = Buffer.from(await (await fetch(`${view.url}api/stage/${n}.png`)).arrayBuffer());
    const file = fs.readFileSync(path.join(work, 'render', `frame${F}-${n}.png`));
    if (!served.equals(file)) { same = false; console.log('  differs: ' + n); }
  }
  check('the stage images are lxguard render\'s, byte for byte', same, names.join(','));

  // For a person to look at: the frame with its objects, before the CR is edited.
  await page.screenshot({ path: process.env.LXG_SHOT });
  check('a screenshot is saved', fs.statSync(process.env.LXG_SHOT).size > 10000, process.env.LXG_SHOT);

  // Drag the CR's right and far edges inwards on the top view, with the mouse.
  const before = await page.evaluate(() => ({ ...window.lxg.cr }));
  for (const [edge, dx, dy] of [['x1', -40, 0], ['y1', 0, 25]]) {
    const h = await page.evaluate((n) => window.lxg.planHandle(n), edge);
    await page.mouse.move(h.x, h.y);
    await page.mouse.down();
    await page.mouse.move(h.x + dx / 2, h.y + dy / 2, { steps: 4 });
    await page.mouse.move(h.x + dx, h.y + dy, { steps: 4 });
    await page.mouse.up();
  }
  const after = await page.evaluate(() => ({ ...window.lxg.cr }));
  check('dragging moved the CR\'s x and y edges', after.x1 < before.x1 && after.y1 < before.y1 && after.x0 === before.x0,
        JSON.stringify(after));
  const typed = await page.$eval('#cr-x1', (e) => Number(e.value));
  check('the CR numbers follow the drag', typed === after.x1, typed);
  const saved = path.join(work, 'site.json');
  await page.$eval('#save-path', (e, p) => { e.value = p; }, saved);
  await page.click('#save');
  await waitFor(page, () => window.lxg.saved, null, 'the save');
  const s = await page.evaluate(() => window.lxg.saved);
  check('save writes the config where the user said', s && s.ok && fs.existsSync(saved), JSON.stringify(s));
  const chk = spawnSync(bin, ['config', '--check', saved], { encoding: 'utf8' });
  let cr = null;
  try { cr = JSON.parse(chk.stdout).cr_mm; } catch (e) { /* reported below */ }
  check('lxguard config --check accepts the saved config', chk.status === 0, chk.stderr);
  check('the saved config has the dragged CR', cr && cr.x[1] === after.x1 && cr.y[1] === after.y1 && cr.x[0] === before.x0,
        JSON.stringify(cr));
  // Only the page itself may command the server (save writes files): not another site's page.
  const evil = path.join(work, 'evil.json');
  const cross = await fetch(`${view.url}api/save`, { method: 'POST', headers: { 'Content-Type': 'application/json',
    Origin: 'http://evil.example' }, body: JSON.stringify({ path: evil, config: {} }) });
  const plain = await fetch(`${view.url}api/save`, { method: 'POST', headers: { 'Content-Type': 'text/plain' },
    body: JSON.stringify({ path: evil, config: {} }) });
  check('a save from another origin, or not as JSON, is refused', cross.status === 403 && plain.status === 403 &&
        !fs.existsSync(evil), `${cross.status} ${plain.status}`);
  // The next sweep is processed with it: step, and compare with lxguard run on the saved config.
  await shown(page, F);
  await page.click('#step');
  check(`step shows frame ${F + 1}`, await shown(page, F + 1));
  const edited = runReports(saved);
  const next = await page.evaluate(() => window.lxg.cloud.cr);
  check('the next sweep\'s CR points change with the saved CR', next !== base[F + 1].cr_points, `${next}`);
  check('... and are lxguard run\'s with the saved config', next === edited[F + 1].cr_points,
        `${next} vs ${edited[F + 1].cr_points}`);
  check('... and so are its objects', JSON.stringify(await page.evaluate(() => window.lxg.objects)) ===
        JSON.stringify(edited[F + 1].objects));

  // Calibrate on the next sweeps (the page proposes the config's count; golden mode: one sweep,
  // and the one after is monitored against the new background).
  const golden = base[F].background.mode === 'golden';
  const calN = await page.$eval('#cal-n', (e) => Number(e.value));
  const fc = await page.evaluate(() => window.lxg.frame);
  await page.click('#calibrate');
  await waitFor(page, () => /calibrating/.test(document.getElementById('action-result').textContent), null, 'calibrate');
  await page.click('#step');
  await shown(page, fc + 1);
  const calState = await page.evaluate(() => window.lxg.status.report.state);
  await page.click('#step');
  await shown(page, fc + 2);
  const afterState = await page.evaluate(() => window.lxg.status.report.state);
  check(`calibrate on the next ${calN} sweeps: they calibrate` + (golden ? ', the one after is monitored' : ''),
        calState === 'calibrating' && (golden ? afterState !== 'calibrating' : afterState === 'calibrating'),
        `${calState}, ${afterState}`);

  // Play at the VLP-16's rate (the capture's own timing): the page keeps up.
  await page.$eval('#speed', (e) => { e.value = '1'; });
  const serverFrame = async () => (await (await fetch(`${view.url}api/status`)).json()).frame;
  const shown0 = await page.evaluate(() => window.lxg.shown), frame0 = await serverFrame();
  const tPlay = Date.now();
  await page.click('#play');
  await new Promise((r) => setTimeout(r, 2000));
  const shown1 = await page.evaluate(() => window.lxg.shown), frame1 = await serverFrame();
  await page.click('#pause');
  const secs = (Date.now() - tPlay) / 1000;
  console.log(`info playing: ${((shown1 - shown0) / secs).toFixed(1)} sweeps/s shown, ${((frame1 - frame0) / secs).toFixed(1)} ` +
              'sweeps/s processed by the server (the capture is 10 Hz)');
  check('playing shows sweeps as they come', shown1 - shown0 >= 2 && frame1 > frame0, `${shown1 - shown0} shown`);

  // A bad config in the page: one clear line on the page and in the terminal.
  await page.$eval('#config', (e) => { const c = JSON.parse(e.value); c.detect.threshold = 999; e.value = JSON.stringify(c); });
  await page.click('#apply');
  await waitFor(page, () => !document.getElementById('error').hidden, null, 'the error line');
  const err = await page.$eval('#error', (e) => e.textContent);
  check('a bad config is refused on the page, naming the field', /detect\.threshold/.test(err), err);
  check('... and in the terminal', /lxguard view: config: detect\.threshold/.test(view.err), view.err.trim());

  // A port in use.
  const second = await startView(['--pcap', pcap, '--port', String(view.port)]);
  check('a port in use: exit 2 with one line naming it', second.exit === 2 && second.err.trim().split('\n').length === 1 &&
        second.err.includes(`127.0.0.1:${view.port}`), second.err.trim());
  view.proc.kill('SIGTERM');

  // A capture that is not VLP-16: the reason on the page and in the terminal.
  const other = await startView(['--pcap', process.env.LXG_NOT_VLP16, '--port', '0']);
  await page.goto(other.url, { waitUntil: 'load' });
  await waitFor(page, () => window.lxg && window.lxg.ready && !document.getElementById('error').hidden, null, 'the error');
  const e2 = await page.$eval('#error', (e) => e.textContent);
  check('a capture that is not VLP-16 is named so on the page', /VLP-16|HDL-32|VLP-32/.test(e2), e2);
  check('... and in the terminal, as one line', other.err.trim().split('\n').length === 1 && other.err.includes(e2.split(': ').pop()),
        other.err.trim());
  other.proc.kill('SIGTERM');

  // Live UDP: the capture's payloads sent to the view's port; the page shows run's frames.
  const liveConfig = path.join(work, 'live.json'), udpPort = 20000 + (process.pid % 20000);
  const effective = JSON.parse(execFileSync(bin, baseConfig ? ['config', '--check', baseConfig] : ['config', '--defaults'],
                                            { encoding: 'utf8' }));
  effective.lidar.source_ip = '0.0.0.0';
  effective.lidar.data_port = udpPort;
  fs.writeFileSync(liveConfig, JSON.stringify(effective));
  // (run on the capture with the default filter: the same datagrams reach the pipeline)
  const liveBase = base;
  const live = await startView(['--udp', String(udpPort), '--config', liveConfig, '--play', '--port', '0']);
  await page.goto(live.url, { waitUntil: 'load' });
  await waitFor(page, () => window.lxg && window.lxg.ready, null, 'the live page');
  await sendPayloads(pcap, udpPort, 4);
  await waitFor(page, () => window.lxg.frame >= 10 && window.lxg.cloud.frame === window.lxg.frame, null, 'live frames');
  // One read of the shown report: the stream goes on while the test looks, so the frame it is
  // compared at is the report's own, not one read a moment earlier.
  const liveReport = await page.evaluate(() => window.lxg.status.report);
  const lf = liveReport ? liveReport.frame : -1;
  check('live UDP: the page shows the sweeps as they arrive, no timeline', lf >= 10 &&
        await page.$eval('#timeline', (t) => t.disabled), lf);
  const liveSame = liveReport && JSON.stringify(liveReport) === JSON.stringify(liveBase[lf]);
  if (!liveSame) { console.log('  page: ' + JSON.stringify(liveReport)); console.log('  run:  ' + JSON.stringify(liveBase[lf])); }
  check('live UDP: each shown sweep is lxguard run\'s', liveSame, lf);
  live.proc.kill('SIGTERM');
  await browser.close();
  console.log(`info wall time ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}

main().catch((e) => { console.log('FAILED: ' + e.stack); failed++; })
  .finally(() => {
    for (const p of started) if (p.exitCode === null && p.signalCode === null) p.kill('SIGTERM');
    console.log(`view-browser: ${passed} passed, ${failed} failed`); process.exit(failed ? 1 : 0); });
