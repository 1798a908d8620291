// Drives the aDSL viewer page in headless Chromium for tests/test_viewer_*.py.
// usage: node viewer_driver.mjs plan.json   (prints one JSON object on stdout)
// plan: {url, viewport?: [w, h], steps: [{op, ...}]}; ops: wait, eval, input,
// click, mouse, frame, screenshot; `frame` (plan or step) names an iframe. Results of eval steps go under their name.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const { chromium } = require(process.env.PLAYWRIGHT_CORE || 'playwright-core');

const plan = JSON.parse(readFileSync(process.argv[2], 'utf8'));
const [width, height] = plan.viewport || [1000, 700];
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: [
    '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  ], // launch() gives every run a fresh, empty profile directory
});
const out = { console: [], errors: [] };
try {
  const page = await browser.newPage({ viewport: { width, height } });
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') out.console.push(`${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => out.errors.push(String(e)));
  await page.goto(plan.url, { waitUntil: 'load' });
  for (const step of plan.steps) {
    const frameName = 'frame' in step ? step.frame : plan.frame; // a named iframe (MCP App test); null: the page
    const ctx = frameName ? page.frame({ name: frameName }) : page;
    if (!ctx) throw new Error(`no frame named ${frameName}`);
    switch (step.op) {
      case 'wait':
        await ctx.waitForFunction(step.expr, null, { timeout: step.timeout || 20000 });
        break;
      case 'eval':
        out[step.name] = await ctx.evaluate(step.expr);
        break;
      case 'input':
        await ctx.$eval(step.selector, (e, v) => { e.value = String(v); e.dispatchEvent(new Event('input', { bubbles: true })); }, step.value);
        break;
      case 'click':
        await ctx.click(step.selector);
        break;
      case 'mouse':
        if (step.move_only) await page.mouse.move(step.x, step.y);
        else await page.mouse.click(step.x, step.y);
        break;
      case 'frame':
        await ctx.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
        break;
      case 'screenshot':
        await (step.selector ? page.locator(step.selector) : page).screenshot({ path: step.path });
        break;
      default:
        throw new Error(`unknown op ${step.op}`);
    }
  }
} catch (err) {
  out.errors.push(String(err && err.stack || err));
} finally {
  await browser.close();
}
process.stdout.write(JSON.stringify(out));
