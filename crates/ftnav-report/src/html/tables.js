// Sorting and filtering of the report's long tables. A heading of a table.sortable
// becomes a button: a click sorts the rows by that column (numbers as numbers, other
// text after them), a second click reverses. A table with data-filter="i j" gets a
// picker per listed column above it; rows whose cell differs from a picked value are
// hidden. Without this script the tables are plain tables.
(function () {
  'use strict';
  var each = function (xs, f) { Array.prototype.forEach.call(xs, f); };
  function key(cell) {
    var text = cell.textContent.trim();
    var v = parseFloat(text.replace(/\u2212/g, '-'));
    return isNaN(v) ? text.toLowerCase() : v;
  }
  function compare(a, b) {
    if (typeof a !== typeof b) { return typeof a === 'number' ? -1 : 1; }
    return a < b ? -1 : (a > b ? 1 : 0);
  }
  function sortable(table) {
    var body = table.tBodies[0];
    var heads = table.tHead.rows[0].cells;
    each(heads, function (th, col) {
      var b = document.createElement('button');
      b.type = 'button';
      b.className = 'sort';
      b.title = 'sort by this column';
      while (th.firstChild) { b.appendChild(th.firstChild); }
      th.appendChild(b);
      b.addEventListener('click', function () {
        var up = th.getAttribute('aria-sort') !== 'ascending';
        each(heads, function (h) { h.removeAttribute('aria-sort'); });
        th.setAttribute('aria-sort', up ? 'ascending' : 'descending');
        var rows = Array.prototype.slice.call(body.rows);
        rows.sort(function (r, s) {
          var c = compare(key(r.cells[col]), key(s.cells[col]));
          return up ? c : -c;
        });
        rows.forEach(function (r) { body.appendChild(r); });
      });
    });
  }
  function filterable(table) {
    var cols = (table.getAttribute('data-filter') || '').split(' ').filter(Boolean).map(Number);
    if (!cols.length) { return; }
    var rows = Array.prototype.slice.call(table.tBodies[0].rows);
    var bar = document.createElement('div');
    bar.className = 'table-filter';
    var count = document.createElement('span');
    var pickers = cols.map(function (col) {
      var label = document.createElement('label');
      label.textContent = table.tHead.rows[0].cells[col].textContent + ' ';
      var s = document.createElement('select');
      s.setAttribute('data-column', String(col));
      s.add(new Option('all', ''));
      var seen = [];
      rows.forEach(function (r) {
        var v = r.cells[col].textContent;
        if (seen.indexOf(v) < 0) { seen.push(v); s.add(new Option(v, v)); }
      });
      s.addEventListener('change', apply);
      label.appendChild(s);
      bar.appendChild(label);
      return s;
    });
    function apply() {
      var shown = 0;
      rows.forEach(function (r) {
        var keep = pickers.every(function (s) {
          return !s.value || r.cells[Number(s.getAttribute('data-column'))].textContent === s.value;
        });
        r.hidden = !keep;
        if (keep) { shown += 1; }
      });
      count.textContent = shown + ' of ' + rows.length + ' rows';
    }
    bar.appendChild(count);
    table.parentNode.insertBefore(bar, table);
    apply();
  }
  each(document.querySelectorAll('table.sortable'), sortable);
  each(document.querySelectorAll('table[data-filter]'), filterable);
}());
