// The live page in Debian's Chromium, driven by puppeteer-core (it downloads no browser), as an
// operator would watch it. Prints what it saw:
//   shown SEQ x_e y_e d_e v w w_t AGE   the numbers on the page, 10 times 0.3 s apart; AGE is
//                                       s from that seq's capture to when it was read
//   images N distinct D                 images shown, and how many differed, over those 3 s
//   not running after S s               after a SIGKILL of PID, its row says so
//   running again after S s             and after the supervisor's restart, running again
//   node page.mjs URL SCREENSHOT.png PID COMPONENT
import puppeteer from "puppeteer-core";

const [url, shot, pid, component] = process.argv.slice(2);
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--window-size=1600,1000"],
  defaultViewport: { width: 1600, height: 1000 },
});
const fail = async (why) => { console.error(why); await browser.close(); process.exit(1); };
try {
  const page = await browser.newPage();
  await page.goto(url, { waitUntil: "load" });
  await page.waitForFunction(() => document.getElementById("numbers").dataset.seq &&
                                    document.getElementById("image").dataset.count, { timeout: 10000 });
  await page.waitForFunction((c) => document.querySelector('#status tr[data-component="' + c + '"]'),
                             { timeout: 10000 }, component);
  const hashes = new Set();
  let images = 0;
  for (let k = 0; k < 10; k++) {
    const seen = await page.evaluate(async () => {
      const text = (id) => document.getElementById(id).textContent;
      const img = document.getElementById("image");
      let bytes = new Uint8Array();
      for (let k = 0; k < 5 && !bytes.length; k++) {
        try {  // the page frees an image's URL once the next one is shown: then try that one
          bytes = new Uint8Array(await (await fetch(img.src)).arrayBuffer());
        } catch (e) {}
      }
      let h = 2166136261;
      for (const b of bytes) h = Math.imul(h ^ b, 16777619) >>> 0;
      return { seq: text("n-seq"), values: ["n-x_e", "n-y_e", "n-d_e", "n-v", "n-w", "n-w_t"].map(text),
               at: Date.now(), image: h, count: Number(img.dataset.count) };
    });
    process.stdout.write("shown " + seen.seq + " " + seen.values.join(" ") + " " + seen.at + "\n");
    hashes.add(seen.image);
    images = seen.count;
    await new Promise((r) => setTimeout(r, 300));
  }
  process.stdout.write("images " + images + " distinct " + hashes.size + "\n");
  await page.screenshot({ path: shot });

  const running = () => page.evaluate((c) => {
    const row = document.querySelector('#status tr[data-component="' + c + '"]');
    return row ? row.dataset.running : "absent";
  }, component);
  process.kill(Number(pid), "SIGKILL");
  const killed = Date.now();
  while ((await running()) !== "no") {
    if (Date.now() - killed > 10000) await fail(component + " still shown running 10 s after the kill");
    await new Promise((r) => setTimeout(r, 50));
  }
  process.stdout.write("not running after " + ((Date.now() - killed) / 1000).toFixed(2) + " s\n");
  await page.screenshot({ path: shot.replace(/\.png$/, "_killed.png") });
  while ((await running()) !== "yes") {
    if (Date.now() - killed > 20000) await fail(component + " not shown running again 20 s after the kill");
    await new Promise((r) => setTimeout(r, 50));
  }
  process.stdout.write("running again after " + ((Date.now() - killed) / 1000).toFixed(2) + " s\n");
} catch (e) {
  await fail("page.mjs: " + e);
}
await browser.close();
