// Entry point: token, connection, model, header, pages and the hash router.
import { Connection } from './connection.mjs';
import { $$ } from './dom.mjs';
import { startFrameLoop } from './frame_loop.mjs';
import { setupHeader } from './header.mjs';
import { setupStoreBanner } from './store_banner.mjs';
import { StationModel } from './model.mjs';
import { OperatePage } from './pages/operate.mjs';
import { ReviewPage } from './pages/review.mjs';
import { SystemPage } from './pages/system.mjs';
import { TeachPage } from './pages/teach.mjs';
import { TunePage } from './pages/tune.mjs';
import { setRestToken } from './rest.mjs';
import { onRoute } from './router.mjs';
import { takeToken } from './token.mjs';

const token = takeToken();
setRestToken(token);
const connection = new Connection(token);
const model = new StationModel(connection, token);
const context = { connection, model };

const pages = {
  operate: new OperatePage(document.getElementById('page-operate'), context),
  teach: new TeachPage(document.getElementById('page-teach'), context),
  tune: new TunePage(document.getElementById('page-tune'), context),
  review: new ReviewPage(document.getElementById('page-review'), context),
  system: new SystemPage(document.getElementById('page-system'), context),
};
setupHeader(connection, model);
setupStoreBanner();

let current = null;
onRoute(({ page, params }) => {
  const name = pages[page] ? page : 'operate';
  for (const section of $$('main > .page')) section.classList.toggle('active', section.dataset.page === name);
  for (const tab of $$('#tabs a')) tab.classList.toggle('active', tab.dataset.page === name);
  if (current && current !== pages[name]) current.hide?.();
  current = pages[name];
  current.show?.(params);
});

startFrameLoop(connection);
connection.connect();

// For the browser tests and for debugging from the console.
window.krhr = { connection, model, pages };
