// Shared by the browser tests: Debian's Chromium through playwright-core (never a downloaded
// browser), and a page opened with its console errors collected.
import { chromium } from 'playwright-core';

/** Launch headless Chromium with the flags these machines need. */
export function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-quic', '--no-first-run'],
    // playwright gives every launch a fresh temporary profile
  });
}

/** A new page of `browser` at `url`, ready (status 'ready'), and the errors it logs. */
export async function openPage(browser, url, viewport = { width: 1280, height: 700 }) {
  const page = await browser.newPage({ viewport });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  // name the resource behind a "Failed to load resource" console error
  page.on('response', (r) => { if (r.status() >= 400) errors.push(`HTTP ${r.status()} for ${r.url()}`); });
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById('status')?.textContent === 'ready', null, { timeout: 30000 });
  return { page, errors };
}
