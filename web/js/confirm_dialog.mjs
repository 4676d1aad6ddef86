// Dialogs that never cover STOP. A confirmation (safety-relevant changes, discarding edits) is
// a non-modal <dialog> over a backdrop that covers the page but not the header: the rest of
// the page is made inert while it is open, the header's STOP stays live, and STOP (button,
// Esc, space) cancels every open dialog: what it asked about no longer applies.
import { esc } from './dom.mjs';

const open = new Set();

function setPageInert(inert) {
  for (const node of document.querySelectorAll('main, .banner, #tabs, #hdr-take')) node.inert = inert;
  document.body.classList.toggle('dialog-open', inert);
}

// Shows `dialog` (already filled) until `finish(value)` is called; resolves with the value.
// `cancelValue` is what STOP resolves it with.
export function showDialog(dialog, { cancelValue = false, onShown = null } = {}) {
  return new Promise((resolve) => {
    const backdrop = document.createElement('div');
    backdrop.className = 'dialog-backdrop';
    dialog.classList.add('station-dialog');
    document.body.append(backdrop, dialog);
    const entry = {
      dialog,
      finish: (value) => {
        if (!open.has(entry)) return;
        open.delete(entry);
        dialog.close();
        dialog.remove();
        backdrop.remove();
        if (!open.size) setPageInert(false);
        resolve(value);
      },
      cancel: () => entry.finish(cancelValue),
    };
    open.add(entry);
    setPageInert(true);
    dialog.show();
    onShown?.(entry);
  });
}

// Closes every open dialog as if cancelled (STOP does this).
export function cancelAllDialogs() {
  for (const entry of [...open]) entry.cancel();
}

export const dialogOpen = () => open.size > 0;

// A confirmation: resolves true on confirm, false on cancel (or STOP).
export function confirmDialog({ title, html, ok = 'Confirm', cancel = 'Cancel', danger = false }) {
  const dialog = document.createElement('dialog');
  dialog.innerHTML = `<h3>${esc(title)}</h3><div class="dialog-body">${html}</div>
    <div class="row"><button type="button" data-answer="no">${esc(cancel)}</button>
    <button type="button" data-answer="yes" class="${danger ? 'danger' : 'primary'}">${esc(ok)}</button></div>`;
  return showDialog(dialog, {
    onShown: (entry) => {
      dialog.addEventListener('click', (e) => {
        const answer = e.target.closest('[data-answer]')?.dataset.answer;
        if (answer) entry.finish(answer === 'yes');
      });
      dialog.querySelector('[data-answer="no"]').focus();
    },
  });
}

// A choice between several answers: resolves with the chosen value, or `cancelValue`.
// choices: [{value, label, kind: 'primary'|'danger'|''}]
export function choiceDialog({ title, html, choices, cancelValue = null }) {
  const dialog = document.createElement('dialog');
  dialog.innerHTML = `<h3>${esc(title)}</h3><div class="dialog-body">${html}</div>
    <div class="row">${choices.map((c, i) =>
      `<button type="button" data-choice="${i}" class="${esc(c.kind ?? '')}">${esc(c.label)}</button>`).join('')}</div>`;
  return showDialog(dialog, {
    cancelValue,
    onShown: (entry) => {
      dialog.addEventListener('click', (e) => {
        const i = e.target.closest('[data-choice]')?.dataset.choice;
        if (i !== undefined) entry.finish(choices[Number(i)].value);
      });
      dialog.querySelector('[data-choice]')?.focus();
    },
  });
}
