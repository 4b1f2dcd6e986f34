// Screenshots of a slosh-ecs run in the Lichtblick viewer (the open-source Foxglove Studio),
// headless: serves the built web app with the project's layout as its default, opens the
// MCAP file through the app's remote-file data source at each requested instant, and saves
// what the window shows. See tools/viewer/README.md.
//
//   node screenshots.mjs --app LICHTBLICK/web/.webpack --mcap out/case1.mcap \
//        --layout docs/foxglove-layout.json --out docs/images --at 1.0 --at 1.8 --at 2.6

import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import puppeteer from "puppeteer-core";

const here = path.dirname(fileURLToPath(import.meta.url));

function parseArgs(argv) {
  const args = { at: [], port: 8137, chromium: "/usr/bin/chromium", settle: 25, prefix: "viewer" };
  for (let i = 0; i < argv.length; i += 2) {
    const [key, value] = [argv[i].replace(/^--/, ""), argv[i + 1]];
    if (value === undefined) throw new Error(`--${key} needs a value`);
    if (key === "at") args.at.push(Number(value));
    else args[key] = value;
  }
  for (const key of ["app", "mcap", "layout", "out"]) {
    if (!args[key]) throw new Error(`--${key} is required`);
  }
  if (args.at.length === 0 || args.at.some((t) => !(t >= 0))) {
    throw new Error("give one or more --at T (seconds of simulated time, T ≥ 0)");
  }
  return args;
}

/// A directory that serves the app with the layout as its default (the app's self-hosting
/// placeholder in index.html) and the MCAP file beside it.
function serveDir(app, mcap, layout) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "slosh-viewer-"));
  for (const entry of fs.readdirSync(app)) {
    if (entry !== "index.html") fs.symlinkSync(path.join(app, entry), path.join(dir, entry));
  }
  const placeholder = "/*LICHTBLICK_SUITE_DEFAULT_LAYOUT_PLACEHOLDER*/";
  const index = fs.readFileSync(path.join(app, "index.html"), "utf8");
  if (!index.includes(placeholder)) throw new Error(`${app}/index.html has no layout placeholder`);
  const layoutJson = JSON.stringify(JSON.parse(fs.readFileSync(layout, "utf8")));
  fs.writeFileSync(path.join(dir, "index.html"), index.replace(placeholder, layoutJson));
  fs.symlinkSync(path.resolve(mcap), path.join(dir, "run.mcap"));
  return dir;
}

/// T seconds after the Unix epoch (slosh-ecs logs simulated time from 0), as RFC 3339.
function rfc3339(t) {
  const whole = Math.floor(t);
  const nanos = Math.round((t - whole) * 1e9);
  const date = new Date(whole * 1000).toISOString().replace(/\.\d+Z$/, "");
  return `${date}.${String(nanos).padStart(9, "0")}Z`;
}

const args = parseArgs(process.argv.slice(2));
fs.mkdirSync(args.out, { recursive: true });
const dir = serveDir(args.app, args.mcap, args.layout);
const server = spawn("python3", [path.join(here, "serve.py"), dir, String(args.port)], {
  stdio: "inherit",
});
// Wait for the server to answer (up to 10 s).
for (let tries = 0; ; tries++) {
  try {
    await fetch(`http://127.0.0.1:${args.port}/index.html`);
    break;
  } catch (error) {
    if (tries >= 100) throw new Error(`serve.py did not answer on port ${args.port}: ${error}`);
    await new Promise((resolve) => setTimeout(resolve, 100));
  }
}
const browser = await puppeteer.launch({
  executablePath: args.chromium,
  headless: true,
  args: [
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--window-size=1600,1000",
  ],
  defaultViewport: { width: 1600, height: 1000 },
});
try {
  for (const t of args.at) {
    const page = await browser.newPage();
    page.on("console", (msg) => {
      if (msg.type() === "error") console.error(`  page: ${msg.text().slice(0, 200)}`);
    });
    const base = `http://127.0.0.1:${args.port}`;
    const url =
      `${base}/?ds=remote-file&ds.url=${encodeURIComponent(`${base}/run.mcap`)}` +
      `&time=${encodeURIComponent(rfc3339(t))}`;
    await page.goto(url, { waitUntil: "networkidle0", timeout: 120000 });
    // The panels draw after the data source has indexed the file and seeked; the left
    // sidebar (panel settings, empty until a panel is selected), where the app opened it,
    // is closed with its shortcut, so the panels get the whole window.
    await new Promise((resolve) => setTimeout(resolve, (args.settle * 1000) / 2));
    const sidebarOpen = await page.evaluate(() =>
      document.body.innerText.includes("Select a panel to edit its settings"),
    );
    if (sidebarOpen) await page.keyboard.press("[");
    await new Promise((resolve) => setTimeout(resolve, (args.settle * 1000) / 2));
    const file = path.join(args.out, `${args.prefix}_t${t.toFixed(2)}.png`);
    await page.screenshot({ path: file });
    console.log(`${file}: t = ${t} s`);
    await page.close();
  }
} finally {
  await browser.close();
  server.kill();
  fs.rmSync(dir, { recursive: true, force: true });
}
