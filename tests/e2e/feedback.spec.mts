/**
 * The feedback a player gets besides the picture, in Debian's Chromium against the real server
 * and the built client: the synth graph rendered offline (a fire event is not silent, a muted one
 * is, a panned one is louder on its side), the live engine unlocked by a key press and playing
 * the own ship's shots, and the help overlay (opens by itself on a first visit and with `?`,
 * shows the bindings, traps focus, remaps a key that then flies the ship) with settings that
 * survive a reload (the remapped key, volume and mute, the view; the URL's view wins).
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && npm run e2e -w client. Screenshots go to tests/artifacts/ (git-ignored).
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser, Page } from 'playwright-core';
import { artifact, hook, newPage, type Server, serverAndBrowser, waitForHook } from './config.mts';

let server: Server;
let browser: Browser;
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

interface Loudness {
  rms: number;
  rmsLeft: number;
  rmsRight: number;
  peak: number;
  seconds: number;
}
interface AudioState {
  running: boolean;
  volume: number;
  muted: boolean;
  gain: number;
  voices: number;
  maxVoices: number;
  played: number;
  dropped: number;
  thrusting: boolean;
}
type AudioHook = {
  playSound(name: string, bearing?: number, distance?: number): boolean;
  renderSound(name: string, opts?: Record<string, unknown>): Promise<Loudness>;
  audio: AudioState;
  helpOpen: boolean;
};

function render(page: Page, name: string, opts: Record<string, unknown> = {}): Promise<Loudness> {
  return page.evaluate(([n, o]) => (window as unknown as { __kappa: AudioHook }).__kappa.renderSound(n, o), [name, opts] as const);
}

function audio(page: Page): Promise<AudioState> {
  return page.evaluate(() => (window as unknown as { __kappa: AudioHook }).__kappa.audio);
}

function helpOpen(page: Page): Promise<boolean> {
  return page.evaluate(() => (window as unknown as { __kappa: AudioHook }).__kappa.helpOpen);
}

/** The bindings shown in the help overlay: action → key codes. */
function shownBindings(page: Page): Promise<Record<string, string[]>> {
  return page.evaluate(() => {
    const out: Record<string, string[]> = {};
    for (const b of document.querySelectorAll<HTMLElement>('#help-keys button.binding[data-code]')) {
      const a = b.dataset['action'] ?? '?';
      (out[a] ??= []).push(b.dataset['code'] ?? '');
    }
    return out;
  });
}

async function hostMatch(): Promise<string> {
  const res = await fetch(`${server.base}/api/matches`, {
    method: 'POST',
    headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ surface: 'torus', max_players: 4, options: { pvp: false, friendly_fire: false, lives: 3, rocks: false } }),
  });
  assert.ok(res.status < 300, `hosted a match (${res.status})`);
  return ((await res.json()) as { id: string }).id;
}

async function waitPlaying(page: Page): Promise<void> {
  await waitForHook(page);
  await page.waitForFunction(
    () => {
      const k = (window as unknown as { __kappa: { live: boolean; inMatch: boolean; mySlot: number | null } }).__kappa;
      return k.inMatch && k.live && k.mySlot !== null;
    },
    undefined,
    { timeout: 20000 },
  );
}

test('the synth graph renders offline: a fire event sounds, a muted one is silent', async () => {
  const errors: string[] = [];
  const page = await newPage(browser, errors, 'audio');
  await page.goto(`${server.base}/?demo=torus&ships=1&rocks=0&bullets=1`);
  await waitForHook(page);
  const fire = await render(page, 'fire');
  assert.ok(fire.seconds > 0.1, `rendered ${fire.seconds} s`);
  assert.ok(fire.rms > 0.01, `a fire event is not silent (RMS ${fire.rms.toFixed(4)})`);
  const muted = await render(page, 'fire', { muted: true });
  assert.equal(muted.peak, 0, `a muted fire event is silent (peak ${muted.peak})`);
  const zero = await render(page, 'fire', { volume: 0 });
  assert.equal(zero.peak, 0, 'volume 0 is silent');
  const half = await render(page, 'fire', { volume: 0.5 });
  assert.ok(Math.abs(half.rms / fire.rms - 0.25) < 0.02, `volume ½ is a quarter of the amplitude (${(half.rms / fire.rms).toFixed(3)})`);
  const right = await render(page, 'fire', { where: { bearing: -Math.PI / 2, distance: 0 } });
  assert.ok(right.rmsRight > 3 * right.rmsLeft, `a source to the right is heard on the right (L ${right.rmsLeft.toFixed(4)}, R ${right.rmsRight.toFixed(4)})`);
  const far = await render(page, 'fire', { where: { bearing: 0, distance: 2 } });
  assert.ok(far.rms < 0.3 * fire.rms && far.rms > 0, `a far source is quieter (${(far.rms / fire.rms).toFixed(3)})`);
  for (const name of ['thrust', 'rockSmall', 'rockMedium', 'rockLarge', 'shipExplosion', 'waveStarted', 'roundOver']) {
    const l = await render(page, name);
    assert.ok(l.rms > 0.005, `${name} is not silent (RMS ${l.rms.toFixed(4)})`);
  }
  assert.deepEqual(errors, [], 'no console errors');
  await page.close();
});

test('a key press unlocks the sound; the own ship fires at the cooldown and thrusts', async () => {
  const errors: string[] = [];
  const page = await newPage(browser, errors, 'engine');
  await page.goto(`${server.base}/?demo=torus&ships=1&rocks=0&bullets=1`);
  await waitForHook(page);
  assert.equal((await audio(page)).running, false, 'no audio before a user gesture');
  await page.keyboard.down('Space');
  await page.waitForTimeout(1000);
  await page.keyboard.up('Space');
  let a = await audio(page);
  assert.equal(a.running, true, 'the context runs after the key press');
  // held for ~1 s at one shot per 12 ticks: about 5 shots, however the frames fell
  assert.ok(a.played >= 4 && a.played <= 7, `shots at the fire cooldown (${a.played})`);
  await page.keyboard.down('ArrowUp');
  await page.waitForTimeout(200);
  assert.equal((await audio(page)).thrusting, true, 'the thrust loop while thrust is held');
  await page.keyboard.up('ArrowUp');
  await page.waitForTimeout(100);
  assert.equal((await audio(page)).thrusting, false, 'and not after');
  // the event API on the live engine: a burst of explosions keeps to the voice bound
  const started = await page.evaluate(() => {
    const k = (window as unknown as { __kappa: AudioHook }).__kappa;
    let n = 0;
    for (let i = 0; i < 20; i++) {
      n += k.playSound(i % 2 === 0 ? 'rockLarge' : 'shipExplosion', i * 0.3, i * 0.05) ? 1 : 0;
    }
    return n;
  });
  assert.equal(started, 20, 'every explosion started');
  a = await audio(page);
  assert.equal(a.voices, a.maxVoices, `at most ${a.maxVoices} voices at once (${a.voices})`);
  assert.ok(a.dropped >= 20 - a.maxVoices, `the oldest were dropped (${a.dropped})`);
  assert.deepEqual(errors, [], 'no console errors');
  await page.close();
});

test('the help overlay: first visit, ? and Esc, focus, a remapped key, volume and mute survive a reload', async () => {
  const errors: string[] = [];
  const id = await hostMatch();
  const page = await newPage(browser, errors, 'dana', { firstVisit: true });
  await page.goto(`${server.base}/?match=${id}&role=player&name=dana`);
  await waitPlaying(page);
  // a first visit opens the help by itself, on the surface being played
  await page.waitForSelector('#help:not(.hidden)', { timeout: 5000 });
  const dialog = page.locator('#help [role=dialog]');
  assert.equal(await dialog.getAttribute('aria-modal'), 'true');
  assert.match((await page.textContent('#help-surface')) ?? '', /opposite edges of the square are glued/);
  assert.deepEqual(await shownBindings(page), { left: ['ArrowLeft', 'KeyA'], right: ['ArrowRight', 'KeyD'], thrust: ['ArrowUp', 'KeyW'], fire: ['Space'] });
  assert.match((await page.textContent('#help')) ?? '', /Gamepad[\s\S]*right trigger[\s\S]*Touch/);
  await page.screenshot({ path: artifact('e2e-help.png') });
  await page.keyboard.press('Escape');
  assert.equal(await helpOpen(page), false, 'Esc closes it');

  // seen once: a reload does not open it again; `?` does, and `H` closes it
  await page.reload();
  await waitPlaying(page);
  await page.waitForTimeout(300);
  assert.equal(await helpOpen(page), false, 'not again on the next visit');
  await page.keyboard.press('?');
  assert.equal(await helpOpen(page), true, '? opens it');
  // focus stays in the dialog
  for (let i = 0; i < 30; i++) {
    await page.keyboard.press(i % 7 === 6 ? 'Shift+Tab' : 'Tab');
    const inside = await page.evaluate(() => document.querySelector('#help [role=dialog]')?.contains(document.activeElement) === true);
    assert.ok(inside, `focus inside the dialog after ${i + 1} Tab presses`);
  }
  // remap fire to J: click the binding, press the key
  await page.click('#help-keys button[data-action=fire][data-index="0"]');
  assert.match((await page.textContent('#help-remap-status')) ?? '', /Press a key for Fire/);
  await page.keyboard.press('KeyJ');
  assert.deepEqual((await shownBindings(page))['fire'], ['KeyJ']);
  // a reserved key is refused with a message
  await page.click('#help-keys button[data-action=thrust][data-index="1"]');
  await page.keyboard.press('KeyH');
  assert.match((await page.textContent('#help-remap-status')) ?? '', /kept for the help/);
  await page.keyboard.press('Escape'); // cancels the capture, the dialog stays
  assert.equal(await helpOpen(page), true);
  // volume and mute
  await page.locator('#help-volume').fill('30');
  await page.click('#help-mute');
  assert.equal(await page.getAttribute('#help-mute', 'aria-pressed'), 'true');
  let a = await audio(page);
  assert.equal(a.volume, 0.3);
  assert.equal(a.muted, true);
  assert.equal(a.gain, 0);
  await page.keyboard.press('KeyH');
  assert.equal(await helpOpen(page), false, 'H closes it');
  // and the view: the follow camera
  await page.click('#camera-toggle');
  assert.equal((await hook(page)).view.camera, 'follow');

  // a reload: everything is still there, and J fires (the ship's fire button reaches the server)
  await page.goto(`${server.base}/?match=${id}&role=player&name=dana`);
  await waitPlaying(page);
  a = await audio(page);
  assert.equal(a.volume, 0.3, 'volume remembered');
  assert.equal(a.muted, true, 'mute remembered');
  assert.equal((await hook(page)).view.camera, 'follow', 'camera remembered');
  assert.equal(await page.textContent('#mute-toggle'), 'sound: off');
  await page.keyboard.press('?');
  assert.deepEqual(await shownBindings(page), { left: ['ArrowLeft', 'KeyA'], right: ['ArrowRight', 'KeyD'], thrust: ['ArrowUp', 'KeyW'], fire: ['KeyJ'] }, 'the remapped key survives the reload');
  assert.equal(await page.inputValue('#help-volume'), '30');
  assert.equal(await page.getAttribute('#help-mute', 'aria-pressed'), 'true');
  await page.click('#help-close');
  assert.equal(await helpOpen(page), false, 'the Close button closes it');
  const bullets = async (): Promise<number> => (await hook(page)).entities.filter((e) => e.kind === 'bullet').length;
  assert.equal(await bullets(), 0, 'no bullets yet');
  await page.keyboard.down('Space');
  await page.waitForTimeout(400);
  await page.keyboard.up('Space');
  await page.waitForTimeout(300);
  assert.equal(await bullets(), 0, 'Space no longer fires');
  await page.keyboard.down('KeyJ');
  await page.waitForFunction(() => (window as unknown as { __kappa: { entities(): { kind: string }[] } }).__kappa.entities().some((e) => e.kind === 'bullet'), undefined, { timeout: 5000 });
  await page.keyboard.up('KeyJ');

  // a link with an explicit view wins for that visit, without overwriting the saved one
  await page.goto(`${server.base}/?match=${id}&role=player&name=dana&cam=domain&view=elliptic`);
  await waitPlaying(page);
  let h = await hook(page);
  assert.equal(h.view.camera, 'domain', "the URL's camera");
  assert.equal(h.view.kappa, 1, "the URL's κ");
  await page.goto(`${server.base}/?match=${id}&role=player&name=dana`);
  await waitPlaying(page);
  h = await hook(page);
  assert.equal(h.view.camera, 'follow', 'the saved camera again');
  assert.equal(h.view.kappa, 0, 'the own surface again');
  assert.deepEqual(errors, [], 'no console errors');
  await page.close();
});
