//! The HTML page: the vendored three.js (`assets/js`), the viewer's own script
//! (`viewer.js` beside this file) and the plan's data, all inlined.
use super::ViewData;

/// three.js r111, minified (Debian 12's `libjs-three`; see `assets/js/README.md`).
const THREE_JS: &str = include_str!("../../assets/js/three.min.js");
/// three.js's orbit controls (same package and licence).
const ORBIT_CONTROLS_JS: &str = include_str!("../../assets/js/OrbitControls.js");
/// The viewer: builds the scene from the data and plays it.
const VIEWER_JS: &str = include_str!("viewer.js");

/// Collects errors before anything else runs: uncaught exceptions (script errors included),
/// rejected promises and `console.error`, each a line of `#errors`, which tests read.
const ERROR_HOOK_JS: &str = r#"
(function () {
  const out = document.getElementById("errors");
  const report = (m) => { out.textContent += m + "\n"; out.hidden = false; };
  window.addEventListener("error", (e) => report("error: " + e.message + " (" + e.filename + ":" + e.lineno + ")"));
  window.addEventListener("unhandledrejection", (e) => report("unhandled rejection: " + e.reason));
  const original = console.error;
  console.error = function () {
    report("console.error: " + Array.prototype.join.call(arguments, " "));
    original.apply(console, arguments);
  };
})();
"#;

const STYLE: &str = r#"
html, body { margin: 0; height: 100%; overflow: hidden; font: 13px/1.4 sans-serif; }
body { position: relative; }
#view { position: absolute; inset: 0; }
#panel { position: absolute; left: 8px; bottom: 8px; padding: 8px 10px; background: rgba(255,255,255,0.88);
  border: 1px solid #ccd; border-radius: 4px; min-width: 280px; }
#panel h1 { font-size: 14px; margin: 0 0 6px; }
#time { width: 100%; }
.swatch { display: inline-block; width: 10px; height: 10px; margin-right: 5px; border-radius: 2px; }
#errors { position: absolute; right: 8px; top: 8px; margin: 0; color: #b00; background: #fff; }
#status { display: none; }
"#;

/// Escapes text for HTML.
fn html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page showing `data`: one self-contained HTML file, no network needed.
pub fn page(data: &ViewData) -> String {
    // `<` escaped so no string in the data can close the script element.
    let json = serde_json::to_string(data)
        .expect("view data serialises")
        .replace('<', "\\u003c");
    let title = html(&format!("relay view — {}", data.scenario));
    let mut out = String::with_capacity(THREE_JS.len() + json.len() + 16_384);
    out.push_str("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str(&format!(
        "<title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
    ));
    out.push_str("<pre id=\"errors\" hidden></pre>\n");
    out.push_str(&format!("<script>{ERROR_HOOK_JS}</script>\n"));
    out.push_str("<div id=\"view\"></div>\n<div id=\"panel\">\n");
    out.push_str(&format!("<h1>{title}</h1>\n"));
    out.push_str(
        "<button id=\"play\">play</button> \
         <select id=\"speed\" title=\"speed\"><option value=\"0.25\">0.25×</option>\
         <option value=\"0.5\">0.5×</option><option value=\"1\" selected>1×</option>\
         <option value=\"2\">2×</option><option value=\"4\">4×</option></select> \
         <span id=\"clock\"></span>\n<input id=\"time\" type=\"range\" min=\"0\" step=\"1\" \
         value=\"0\">\n<div id=\"arms\"></div>\n</div>\n<pre id=\"status\"></pre>\n",
    );
    out.push_str(&format!(
        "<script type=\"application/json\" id=\"plan-data\">{json}</script>\n"
    ));
    for js in [THREE_JS, ORBIT_CONTROLS_JS, VIEWER_JS] {
        out.push_str("<script>\n");
        out.push_str(js);
        out.push_str("\n</script>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}
