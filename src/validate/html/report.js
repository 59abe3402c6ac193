// report.html's only script: the verdict table sorted by a column (click its
// header) and filtered by verdict (the buttons above it), and the scenario a
// link points into opened.
(function () {
  "use strict";
  const table = document.getElementById("verdict-table");
  const body = table.tBodies[0];
  const rows = () => Array.from(body.rows);
  const buttons = Array.from(document.querySelectorAll("[data-filter]"));
  function filter(by) {
    let shown = 0;
    for (const r of rows()) {
      const show =
        by === "all" ||
        (by === "unexpected" ? r.dataset.expected === "false" : r.dataset.verdict === by);
      r.hidden = !show;
      if (show) shown++;
    }
    document.getElementById("shown").textContent = shown + " of " + rows().length + " shown";
    for (const b of buttons) b.classList.toggle("on", b.dataset.filter === by);
  }
  for (const b of buttons) b.addEventListener("click", () => filter(b.dataset.filter));
  const headers = Array.from(table.tHead.rows[0].cells);
  headers.forEach((th, column) => {
    th.addEventListener("click", () => {
      const ascending = th.dataset.sort !== "ascending";
      for (const h of headers) delete h.dataset.sort;
      th.dataset.sort = ascending ? "ascending" : "descending";
      const text = (r) => r.cells[column].textContent;
      const sorted = rows().sort(
        (a, b) => text(a).localeCompare(text(b), undefined, { numeric: true }) * (ascending ? 1 : -1),
      );
      for (const r of sorted) body.appendChild(r);
    });
  });
  function openTarget() {
    const id = decodeURIComponent(location.hash.slice(1));
    const target = id && document.getElementById(id);
    if (!target) return;
    for (let e = target; e; e = e.parentElement) if (e.tagName === "DETAILS") e.open = true;
    target.scrollIntoView();
  }
  window.addEventListener("hashchange", openTarget);
  filter("all");
  openTarget();
})();
