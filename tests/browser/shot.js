const { chromium } = require('playwright-core');
(async () => {
  const os = require('os'), fs = require('fs'), path = require('path');
  const prof = fs.mkdtempSync(path.join(os.tmpdir(), 'sinew-chromium-'));
  const ctx = await chromium.launchPersistentContext(prof, { executablePath: '/usr/bin/chromium', headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
    viewport: { width: 1000, height: 800 } });
  const page = await ctx.newPage();
  page.on('console', m => console.log('console', m.type(), m.text()));
  page.on('pageerror', e => console.log('pageerror', e.message));
  await page.goto('file://' + path.resolve(process.argv[2]));
  await page.waitForFunction(() => window.sinewViewerReady === true, null, { timeout: 10000 }).catch(e => console.log('not ready', e.message));
  const frame = +(process.argv[4] || 0);
  await page.evaluate((f) => window.sinewViewer.setFrame(f), frame);
  const el = await page.$('.sinew-viewer');
  await el.screenshot({ path: process.argv[3] });
  console.log(JSON.stringify(await page.evaluate(() => window.sinewViewer.devicePaths().map(d => ({n: d.name, t: d.tension, p: d.points.length})))));
  await ctx.close();
})();
