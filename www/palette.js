// One colour palette for the whole page. Skill colours fill only a skill-labelled ego; braking
// and lane changing mark other cars with a rear stripe and an outline, so they never read as a
// skill.

/** Skill labels 0 left, 1 keep, 2 right. */
export const SKILL_COLOURS = ['#3b82f6', '#22c55e', '#f97316'];
/** The ego on the autopilot or driven by hand. */
export const EGO = '#facc15';
/** Other cars: live, replayed. */
export const TRAFFIC = '#cfd8e3';
export const REPLAYED = '#9aa8b8';
/** Brake lights (a rear stripe). */
export const BRAKING = '#ef4444';
/** Lane changing (an outline). */
export const CHANGING = '#e879f9';
/** Road. */
export const ASPHALT = '#50565c';
export const VERGE = '#2b2f33';
