// pdwcam's HTML report in a real browser (Debian's Chromium, headless, software WebGL):
//   node report.test.mjs PDWCAM EXAMPLES_DIR OUT_DIR
// For three examples: writes the report, loads it with the network cut off, and checks that
// there are no console errors, that both 3D views drew (pixels that are not background), that
// the print-order slider and a click on a crossing work, and that the strand graph has every
// crossing. Saves a screenshot of each page in OUT_DIR and prints how long each took to be
// interactive. Exit 0 passed, 1 failed.
import { execFileSync } from 'node:child_process';
import { mkdirSync, statSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import puppeteer from 'puppeteer-core';

const [pdwcam, examples, outDir] = process.argv.slice(2);
if (!pdwcam || !examples || !outDir) {
  console.error('usage: node report.test.mjs PDWCAM EXAMPLES_DIR OUT_DIR');
  process.exit(2);
}
mkdirSync(outDir, { recursive: true });
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';

// Each case: the example, what it must show, and the size limit of its report.
const cases = [
  { name: 'grid-fused-20x20', maxBytes: 5e6, stiffness: true },
  { name: 'circles-sliding', maxBytes: 5e6, stiffness: true, sliding: true },
  { name: 'diagonal-pull-fused-8x8', maxBytes: 5e6, simulation: true },
];

let failures = 0;
function check(ok, what) {
  if (!ok) {
    failures++;
    console.log(`  FAIL ${what}`);
  } else {
    console.log(`  ok   ${what}`);
  }
}

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--ignore-gpu-blocklist', '--window-size=1280,900'],
  defaultViewport: { width: 1280, height: 900 },
});
try {
  for (const c of cases) {
    console.log(`${c.name}:`);
    const html = path.join(outDir, `${c.name}.report.html`);
    execFileSync(pdwcam, ['report', path.join(examples, `${c.name}.json`), '-o', html, '-q'],
                 { stdio: 'inherit' });
    const bytes = statSync(html).size;
    check(bytes < c.maxBytes, `report is ${(bytes / 1e6).toFixed(2)} MB (< ${c.maxBytes / 1e6} MB)`);
    check(!/src=["']https?:|href=["']https?:/.test(readFileSync(html, 'utf8')),
          'no script, style or link fetched from the network');

    const page = await browser.newPage();
    const errors = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.setRequestInterception(true);
    page.on('request', (r) => {
      if (r.url().startsWith('file:') || r.url().startsWith('data:')) r.continue();
      else { errors.push(`network request: ${r.url()}`); r.abort(); }
    });
    const t0 = Date.now();
    await page.goto(pathToFileURL(html).href, { waitUntil: 'load' });
    await page.waitForFunction('window.pdwReport && window.pdwReport.ready', { timeout: 60000 });
    const readyMs = await page.evaluate('window.pdwReport.readyAt');
    console.log(`  interactive after ${readyMs.toFixed(0)} ms (page load to ready; ${Date.now() - t0} ms wall)`);
    const state = await page.evaluate(() => {
      const r = window.pdwReport, data = JSON.parse(document.getElementById('pdw-data').textContent);
      return {
        errors: r.errors,
        drawn: r.toolpath.drawnPixels(),
        simDrawn: r.simulation ? r.simulation.drawnPixels() : null,
        crossings: data.crossings.length,
        sliding: data.crossings.filter((x) => x.type === 'sliding').length,
        graphCrossings: document.querySelectorAll('#graph-svg [data-crossing]').length,
        graphTitles: document.querySelectorAll('#graph-svg title').length,
        stiffnessSvgs: document.querySelectorAll('#stiffness-body svg').length,
        lintRows: document.querySelectorAll('#lint-body tr').length,
        roleRows: document.querySelectorAll('#stats-body table.data')[1].querySelectorAll('tr').length,
        segments: r.drawnSegments(),
      };
    });
    check(state.errors.length === 0, `page script ran without errors ${JSON.stringify(state.errors)}`);
    check(state.drawn.drawn > 0.01 * state.drawn.total,
          `3D toolpath drew ${state.drawn.drawn} of ${state.drawn.total} pixels`);
    check(state.graphCrossings === state.crossings && state.graphTitles > state.crossings,
          `strand graph: ${state.graphCrossings} of ${state.crossings} crossings, ${state.graphTitles} hover titles`);
    check(state.roleRows > 2, `time by role: ${state.roleRows - 1} roles`);
    if (c.stiffness) check(state.stiffnessSvgs >= 1, 'polar stiffness plot shown');
    if (c.sliding) check(state.sliding > 0, `${state.sliding} sliding crossings`);
    if (c.simulation)
      check(state.simDrawn && state.simDrawn.drawn > 0.01 * state.simDrawn.total,
            `simulation drew ${state.simDrawn ? state.simDrawn.drawn : 0} pixels`);

    // The print-order slider, driven by the keyboard as a user would: Home shows nothing
    // printed, End everything again.
    await page.focus('#tp-scrub');
    await page.keyboard.press('Home');
    const atStart = await page.evaluate(() => ({
      segments: window.pdwReport.drawnSegments(), label: window.pdwReport.scrubLabel(),
      drawn: window.pdwReport.toolpath.drawnPixels().drawn }));
    check(atStart.segments === 0 && atStart.label.startsWith('0s of'),
          `slider at the start: ${atStart.segments} segments, "${atStart.label}"`);
    check(atStart.drawn < state.drawn.drawn, `fewer pixels at the start (${atStart.drawn} < ${state.drawn.drawn})`);
    for (let i = 0; i < 5; ++i) await page.keyboard.press('PageUp');
    const partway = await page.evaluate(() => window.pdwReport.drawnSegments());
    check(partway > 0 && partway < state.segments, `slider part way: ${partway} of ${state.segments} segments`);
    await page.keyboard.press('End');
    check(await page.evaluate(() => window.pdwReport.drawnSegments()) === state.segments,
          'slider at the end: the whole print');

    // Click the crossing nearest the view's centre.
    const target = await page.evaluate(() => {
      const data = JSON.parse(document.getElementById('pdw-data').textContent);
      const rect = document.querySelector('#tp-view canvas').getBoundingClientRect();
      const cx = rect.left + rect.width / 2, cy = rect.top + rect.height / 2;
      let best = null;
      for (const x of data.crossings) {
        if (data.crossings.some((y) => y.type === 'sliding') && x.type !== 'sliding') continue;
        const s = window.pdwReport.crossingScreen(x.id);
        const d = Math.hypot(s.x - cx, s.y - cy);
        if (!best || d < best.d) best = { id: x.id, x: s.x, y: s.y, d, type: x.type };
      }
      return best;
    });
    await page.mouse.click(target.x, target.y);
    const info = await page.evaluate(() => {
      const e = document.getElementById('tp-info');
      return { shown: e.classList.contains('shown'), text: e.textContent };
    });
    check(info.shown && info.text.includes(`Crossing ${target.id}: ${target.type}`),
          `click on crossing ${target.id} (${target.type}) shows it: "${info.text.slice(0, 60)}..."`);
    if (target.type === 'sliding')
      check(/channel.*clear height/.test(info.text) && /clearance/.test(info.text),
            'a sliding crossing shows its channel and clearance');

    check(errors.length === 0, `no console errors or network requests ${JSON.stringify(errors)}`);
    await page.screenshot({ path: path.join(outDir, `${c.name}.png`), fullPage: true });
    await page.close();
  }
} finally {
  await browser.close();
}
console.log(failures === 0 ? 'all browser checks passed' : `${failures} browser checks failed`);
process.exit(failures === 0 ? 0 : 1);
