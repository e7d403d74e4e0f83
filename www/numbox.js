// Number boxes that show a long value rounded, and stand for the exact one.
//
// A shared URL can carry values to 17 digits (`?fc=0.12403517108...`), which a phone's narrow
// box cuts off at its edge. The box shows the value to SHOWN_DIGITS significant digits instead,
// and reads back the exact value until someone edits the box: the page solves the problem the
// URL names, and the box stays readable.

/** Significant digits a box shows of a value set from outside (a URL, a preset). */
export const SHOWN_DIGITS = 6;

const exact = new WeakMap(); // box -> { shown, value }: the exact value behind a rounded box

/** Puts `value` (a number or its text) into `box`, rounded where it is long. */
export function showValue(box, value) {
  const text = String(value);
  const v = Number(text);
  const shown = Number.isFinite(v) && text.trim() !== '' ? String(Number(v.toPrecision(SHOWN_DIGITS))) : text;
  box.value = shown;
  if (shown !== text && Number(shown) !== v) exact.set(box, { shown, value: v });
  else exact.delete(box);
}

/** The number `box` stands for: the exact value behind its rounded text, or what it shows. */
export function readValue(box) {
  const e = exact.get(box);
  return e && box.value === e.shown ? e.value : parseFloat(box.value);
}
