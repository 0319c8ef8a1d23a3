// Opens a study's report/index.html in Debian's headless Chromium (playwright-core drives it;
// no browser is downloaded) and checks that every figure loads (no broken image), that the
// table of our numbers beside the paper's is there, and that the page logs no console error;
// keeps a screenshot. usage: node check_report.js INDEX_HTML SCREENSHOT_PNG
const { chromium } = require('playwright-core');
const path = require('path');

(async () => {
  const [index, shot] = process.argv.slice(2);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('requestfailed', (r) => problems.push('failed to load: ' + r.url()));
  await page.goto('file://' + path.resolve(index), { waitUntil: 'load' });
  const images = await page.$$eval('img', (imgs) => imgs.map((i) => ({ src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0 })));
  if (images.length === 0) problems.push('no figure on the page');
  for (const i of images) if (!i.ok) problems.push('broken image: ' + i.src);
  const tables = await page.$$eval('table', (ts) => ts.map((t) => t.innerText));
  if (!tables.some((t) => t.includes('paper') && t.includes('ours'))) problems.push('no table of our numbers beside the paper\'s');
  await page.screenshot({ path: shot, fullPage: true });
  await browser.close();
  if (problems.length) {
    console.log(problems.map((p) => 'FAIL: ' + p).join('\n'));
    process.exit(1);
  }
  console.log(`check_report: ${images.length} figures loaded, the table is there, no console errors; screenshot ${shot}`);
})().catch((e) => { console.log('FAIL: ' + e.message); process.exit(1); });
