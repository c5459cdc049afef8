/**
 * The words of the HUD's feedback (pure: no DOM; `hud.ts` shows them): the kill feed's lines
 * ("ann shot ben — across a glued edge", "bot 1 was hit by a rock"), score pop-ups, the wave
 * banner, the respawn countdown and the players line's status.
 */

import type { FeedbackEvent } from '../net/feedback';

/** The player's name as the feed writes it ("you" for this viewer's own player). */
function who(name: string, slot: number, mySlot: number | null): string {
  if (mySlot !== null && slot === mySlot) return 'you';
  return name === '' ? `player ${slot + 1}` : name;
}

/** The kill-feed line of a death event, or null for other events. */
export function killLine(e: FeedbackEvent, mySlot: number | null): string | null {
  if (e.kind !== 'death') return null;
  const victim = who(e.name, e.slot, mySlot);
  if (e.bySlot < 0) {
    return `${victim} ${victim === 'you' ? 'were' : 'was'} hit by a rock`;
  }
  const edge = e.acrossEdge === true ? ' — across a glued edge' : '';
  if (e.bySlot === e.slot) {
    return `${victim} shot ${victim === 'you' ? 'yourself' : 'themselves'}${edge}`;
  }
  return `${who(e.byName, e.bySlot, mySlot)} shot ${victim}${edge}`;
}

/** The pop-up of a score event ("+20 ann"), or null when it added nothing. */
export function scorePopup(e: FeedbackEvent, mySlot: number | null): string | null {
  if (e.kind !== 'score' || !(e.points > 0)) return null;
  return mySlot !== null && e.slot === mySlot ? `+${e.points}` : `+${e.points} ${who(e.name, e.slot, mySlot)}`;
}

/** The banner of a wave event. */
export function waveBanner(e: FeedbackEvent): string | null {
  return e.kind === 'wave' ? `Wave ${e.wave}` : null;
}

/**
 * The respawn line of this viewer's downed ship: "Respawning in 1.2 s" from the death's tick, the
 * respawn delay and the shown tick, "Out of lives — watching (C: next ship)" when none are left; null while alive.
 */
export function respawnLine(alive: boolean, lives: number, deathTick: number, respawnTicks: number, displayTick: number, ticksPerSecond: number): string | null {
  if (alive) return null;
  if (lives <= 0) return 'Out of lives — watching (C: next ship)';
  if (!Number.isFinite(deathTick) || !Number.isFinite(displayTick)) return 'Respawning…';
  const s = Math.max(0, (deathTick + respawnTicks - displayTick) / ticksPerSecond);
  return `Respawning in ${s.toFixed(1)} s`;
}

/**
 * What the HUD's players line says after a player's score and lives: '' while flying,
 * " (respawning)" while a ship is due, " out — watching" with no lives left (the player watches
 * until the next round).
 */
export function playerStatus(alive: boolean, lives: number): string {
  if (alive) return '';
  return lives <= 0 ? ' out — watching' : ' (respawning)';
}
