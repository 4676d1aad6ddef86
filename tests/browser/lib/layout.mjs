// Layout checks at a screen size: every visible control inside the window's width and not cut
// off by a container that hides its overflow, no two controls overlapping, and named parts fully
// on screen together (e.g. the pose and the jog pad on Operate).

// Problems of the page as it is shown (at the current scroll position): [text].
export async function layoutProblems(page) {
  return page.evaluate(() => {
    const problems = [];
    const vw = document.documentElement.clientWidth;
    const shown = (el) => {
      const r = el.getBoundingClientRect();
      if (r.width < 1 || r.height < 1 || el.closest('[hidden]') || el.offsetParent === null) return null;
      if (getComputedStyle(el).visibility === 'hidden') return null;
      return r;
    };
    const name = (el) => {
      const text = (el.getAttribute('aria-label') || el.textContent || el.getAttribute('placeholder') || el.type || '').trim().replace(/\s+/g, ' ').slice(0, 30);
      const page = el.closest('.page')?.dataset.page ?? 'header';
      return `${page}: ${el.tagName.toLowerCase()} "${text}"`;
    };
    const controls = [...document.querySelectorAll('button, input, select, textarea, summary, a[href], .pill')]
      .map((el) => ({ el, r: shown(el) })).filter((c) => c.r);
    for (const { el, r } of controls) {
      if (r.left < -1 || r.right > vw + 1) problems.push(`${name(el)} outside the window (x ${Math.round(r.left)}..${Math.round(r.right)} of ${vw})`);
      // Cut off by an ancestor that hides what overflows it (scrolling containers are fine).
      for (let a = el.parentElement; a && a !== document.body; a = a.parentElement) {
        const cs = getComputedStyle(a);
        if (!['hidden', 'clip'].includes(cs.overflowX) && !['hidden', 'clip'].includes(cs.overflowY)) continue;
        const ar = a.getBoundingClientRect();
        if (r.left < ar.left - 1 || r.right > ar.right + 1 || r.top < ar.top - 1 || r.bottom > ar.bottom + 1) {
          problems.push(`${name(el)} cut off by its container ${a.className || a.tagName}`);
        }
        break;
      }
    }
    for (let i = 0; i < controls.length; i++) {
      for (let j = i + 1; j < controls.length; j++) {
        const a = controls[i], b = controls[j];
        if (a.el.contains(b.el) || b.el.contains(a.el)) continue;
        const w = Math.min(a.r.right, b.r.right) - Math.max(a.r.left, b.r.left);
        const h = Math.min(a.r.bottom, b.r.bottom) - Math.max(a.r.top, b.r.top);
        if (w > 2 && h > 2) problems.push(`${name(a.el)} overlaps ${name(b.el)} (${Math.round(w)}x${Math.round(h)} px)`);
      }
    }
    return problems;
  });
}

// Whether every element of `selectors` is fully inside the window now: {selector: bool}.
export async function fullyOnScreen(page, selectors) {
  return page.evaluate((list) => Object.fromEntries(list.map((sel) => {
    const el = document.querySelector(sel);
    const r = el?.getBoundingClientRect();
    const header = document.querySelector('.topbar').getBoundingClientRect().bottom;
    return [sel, Boolean(r && r.width > 0 && r.top >= header - 1 && r.bottom <= window.innerHeight + 1 &&
      r.left >= -1 && r.right <= document.documentElement.clientWidth + 1)];
  })), selectors);
}
