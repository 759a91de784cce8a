const { chromium } = require('playwright-core');
(async () => {
  const os = require('os'), fs = require('fs'), path = require('path');
  const prof = fs.mkdtempSync(path.join(os.tmpdir(), 'sinew-chromium-'));
  const ctx = await chromium.launchPersistentContext(prof, { executablePath: '/usr/bin/chromium', headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', ...(process.env.SWS ? ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'] : [])],
    viewport: { width: 1000, height: 800 } });
  const page = await ctx.newPage();
  page.on('console', m => console.log('console', m.type(), m.text()));
  page.on('pageerror', e => console.log('pageerror', e.message));
  await page.goto('file://' + path.resolve(process.argv[2]));
  await page.waitForFunction(() => window.sinewViewerReady === true, null, { timeout: 10000 }).catch(e => console.log('not ready', e.message));
  console.log(await page.evaluate(() => !!(window.sinewViewer && window.sinewViewer.gl)));
  await page.screenshot({ path: process.argv[3] });
  await ctx.close();
})();
