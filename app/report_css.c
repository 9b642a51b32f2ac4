/* report_css: see report_css.h. */
#include "app/report_css.h"

/* Responsive: one column, the table in its own horizontal scroller, media
 * no wider than the screen; dark text on white, system fonts only. */
const char report_css[] =
    "*{box-sizing:border-box}\n"
    "body{margin:0 auto;max-width:72rem;padding:0.75rem;font:16px/1.45 system-ui,-apple-system,"
    "'Segoe UI',Roboto,'DejaVu Sans',sans-serif;color:#1b1b1f;background:#fff}\n"
    "h1{font-size:1.45rem;margin:0.4rem 0}h2{font-size:1.15rem;margin:1.6rem 0 0.5rem;"
    "border-bottom:1px solid #ddd;padding-bottom:0.2rem}\n"
    ".meta{color:#555;font-size:0.9rem;margin:0}\n"
    ".scroll{overflow-x:auto;-webkit-overflow-scrolling:touch;border:1px solid #ddd}\n"
    "table{border-collapse:collapse;font-size:0.85rem;white-space:nowrap}\n"
    "th,td{padding:0.25rem 0.5rem;border-bottom:1px solid #eee;text-align:left}\n"
    "th{background:#f4f4f6;position:sticky;top:0}td.num{text-align:right;"
    "font-variant-numeric:tabular-nums}\n"
    "tr.base td{color:#555}td.worse{background:#fde2e1;color:#8a1010;font-weight:600}\n"
    "td.better{color:#0b6b2b}.status{padding:0.5rem 0.75rem;border-radius:4px}\n"
    ".status.ok{background:#e3f4e8}.status.bad{background:#fde2e1}\n"
    "img,video,svg{max-width:100%;height:auto;display:block}\n"
    "figure{margin:0.5rem 0 1rem}figcaption{font-size:0.85rem;color:#444}\n"
    ".grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(16rem,1fr));gap:0.75rem}\n"
    "pre{overflow-x:auto;background:#f6f6f8;padding:0.5rem;font-size:0.8rem}\n"
    "code,.hash{font-family:'DejaVu Sans Mono',monospace;font-size:0.8rem;word-break:break-all}\n"
    "svg .line{fill:none;stroke:#c0392b;stroke-width:1.5}svg .axis{stroke:#888;stroke-width:1}\n"
    "svg text{font-size:11px;fill:#444}\n"
    "@media (min-width:48rem){body{padding:1.5rem}h1{font-size:1.8rem}}\n";

/* Acts only on report.html?selftest: records errors, then (the page and
 * the video loaded, the video played a moment) writes the checks into a
 * hidden <pre id="selftest"> as JSON. */
const char report_selftest_js[] =
    "(function(){\n"
    "if(!/[?&]selftest(&|=|$)/.test(location.search))return;\n"
    "var errs=[];\n"
    "window.addEventListener('error',function(e){var t=e.target;"
    "errs.push(t&&t.tagName?t.tagName+' '+(t.currentSrc||t.src):String(e.message));},true);\n"
    "var done=false;\n"
    "function report(v,played){if(done)return;done=true;\n"
    "var im=[].slice.call(document.images);\n"
    "var r={images:im.length,loaded:im.filter(function(i){return i.complete&&"
    "i.naturalWidth>0;}).length,rows:document.querySelectorAll('#results tbody tr').length,"
    "errors:errs,video:v?{readyState:v.readyState,duration:v.duration,width:v.videoWidth,"
    "height:v.videoHeight,played:played,error:v.error?v.error.code:0}:null};\n"
    "var o=document.createElement('pre');o.id='selftest';o.hidden=true;"
    "o.textContent=JSON.stringify(r);document.body.appendChild(o);}\n"
    "window.addEventListener('load',function(){\n"
    "var v=document.querySelector('video');if(!v){report(null,0);return;}\n"
    "var t=setTimeout(function(){report(v,v.currentTime);},8000);\n"
    "function go(){if(v.readyState<4)return;v.muted=true;var p=v.play();\n"
    "var fin=function(){setTimeout(function(){clearTimeout(t);report(v,v.currentTime);},300);};\n"
    "if(p&&p.then)p.then(fin,fin);else fin();}\n"
    "v.addEventListener('canplaythrough',go);v.addEventListener('error',function(){"
    "clearTimeout(t);report(v,0);});go();});\n"
    "})();\n";
