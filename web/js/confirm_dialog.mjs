// A modal confirmation (safety-relevant changes). Resolves true on confirm.
import { esc } from './dom.mjs';

export function confirmDialog({ title, html, ok = 'Confirm', danger = false }) {
  return new Promise((resolve) => {
    const dialog = document.createElement('dialog');
    dialog.innerHTML = `<h3>${esc(title)}</h3><div>${html}</div>
      <div class="row"><button data-answer="no">Cancel</button>
      <button data-answer="yes" class="${danger ? 'danger' : 'primary'}">${esc(ok)}</button></div>`;
    document.body.append(dialog);
    const done = (answer) => {
      dialog.close();
      dialog.remove();
      resolve(answer);
    };
    dialog.addEventListener('cancel', (e) => { e.preventDefault(); done(false); });
    dialog.addEventListener('click', (e) => {
      const answer = e.target.closest('[data-answer]')?.dataset.answer;
      if (answer) done(answer === 'yes');
    });
    dialog.showModal();
    dialog.querySelector('[data-answer="yes"]').focus();
  });
}
