//! Shared by the tests: where the C headers are, and a reader for the small, regular subset of
//! C they are written in (comments, #define, typedef struct/enum, DENER_API declarations).
#![allow(dead_code)] // each test file uses a different part

use std::path::PathBuf;

/// Directories holding dener/dener.h and dener/render.h: `DENER_INCLUDE_DIR` (an installed
/// prefix's include/) if set, else this source tree's.
pub fn include_dirs() -> Vec<PathBuf> {
    if let Some(dir) = std::env::var_os("DENER_INCLUDE_DIR").filter(|d| !d.is_empty()) {
        return vec![PathBuf::from(dir)];
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../..");
    vec![root.join("capi/include"), root.join("frontends/render/include")]
}

pub fn read_header(name: &str) -> String {
    for dir in include_dirs() {
        let path = dir.join("dener").join(name);
        if let Ok(text) = std::fs::read_to_string(&path) {
            return text;
        }
    }
    panic!("dener/{} not found in {:?} (set DENER_INCLUDE_DIR)", name, include_dirs());
}

/// The headers this build of dener-sys mirrors.
pub fn headers() -> Vec<String> {
    let mut h = vec![read_header("dener.h")];
    if cfg!(feature = "render") {
        h.push(read_header("render.h"));
    }
    h
}

#[derive(Debug, Default)]
pub struct Header {
    /// typedef'd structs in order, each with its field names in order.
    pub structs: Vec<(String, Vec<String>)>,
    /// Enumerators and integer #defines.
    pub constants: Vec<String>,
    /// Functions declared with DENER_API or DENER_RENDER_API.
    pub functions: Vec<String>,
}

pub fn parse(text: &str) -> Header {
    let text = strip_comments(text);
    let mut h = Header::default();
    let mut code = String::new();
    for line in text.lines() {
        let trimmed = line.trim();
        if let Some(rest) = trimmed.strip_prefix("#") {
            // "#define DENER_X 12" (integers only: not DENER_VERSION's string, not macros).
            let words: Vec<&str> = rest.split_whitespace().collect();
            if words.len() == 3 && words[0] == "define" && words[2].parse::<i64>().is_ok() {
                h.constants.push(words[1].to_string());
            }
        } else {
            code.push_str(line);
            code.push('\n');
        }
    }

    let mut rest = code.as_str();
    while let Some(at) = rest.find("typedef struct ") {
        rest = &rest[at + "typedef struct ".len()..];
        let open = match rest.find(&['{', ';'][..]) {
            Some(i) => i,
            None => break,
        };
        if rest.as_bytes()[open] == b';' {
            continue; // an opaque handle: typedef struct dener_world dener_world;
        }
        let name = rest[..open].trim().to_string();
        let close = rest.find('}').expect("unclosed struct");
        let mut fields = Vec::new();
        for decl in rest[open + 1..close].split(';').map(str::trim).filter(|d| !d.is_empty()) {
            // "double x, y, z" declares three fields; "double np_weights[3]" one.
            let mut parts = decl.split(',');
            let first = parts.next().unwrap();
            fields.push(declarator(first.split_whitespace().last().unwrap()));
            for more in parts {
                fields.push(declarator(more));
            }
        }
        h.structs.push((name, fields));
        rest = &rest[close..];
    }

    let mut rest = code.as_str();
    while let Some(at) = find_word(rest, "enum") {
        rest = &rest[at + 4..];
        let open = rest.find('{').expect("enum without body");
        let close = rest.find('}').expect("unclosed enum");
        for item in rest[open + 1..close].split(',').map(str::trim).filter(|i| !i.is_empty()) {
            h.constants.push(item.split('=').next().unwrap().trim().to_string());
        }
        rest = &rest[close..];
    }

    for api in ["DENER_API", "DENER_RENDER_API"] {
        let mut rest = code.as_str();
        while let Some(at) = find_word(rest, api) {
            rest = &rest[at + api.len()..];
            let paren = rest.find('(').expect("declaration without (");
            let name =
                rest[..paren].split(|c: char| !c.is_alphanumeric() && c != '_').rfind(|w| !w.is_empty());
            h.functions.push(name.expect("declaration without a name").to_string());
        }
    }
    h
}

fn declarator(d: &str) -> String {
    let d = d.trim().trim_start_matches('*');
    match d.find('[') {
        Some(i) => d[..i].trim().to_string(),
        None => d.to_string(),
    }
}

/// The offset of `word` in `text` where it is not part of a longer identifier.
fn find_word(text: &str, word: &str) -> Option<usize> {
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let bytes = text.as_bytes();
    let mut from = 0;
    while let Some(i) = text[from..].find(word) {
        let at = from + i;
        let end = at + word.len();
        let before_ok = at == 0 || !ident(bytes[at - 1]);
        let after_ok = end == bytes.len() || !ident(bytes[end]);
        if before_ok && after_ok {
            return Some(at);
        }
        from = end;
    }
    None
}

fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    loop {
        let block = rest.find("/*");
        let line = rest.find("//");
        match (block, line) {
            (Some(b), l) if l.map_or(true, |l| b < l) => {
                out.push_str(&rest[..b]);
                let end = rest[b + 2..].find("*/").expect("unclosed comment");
                out.push(' ');
                rest = &rest[b + 2 + end + 2..];
            }
            (_, Some(l)) => {
                out.push_str(&rest[..l]);
                rest = match rest[l..].find('\n') {
                    Some(n) => &rest[l + n..],
                    None => "",
                };
            }
            _ => {
                out.push_str(rest);
                return out;
            }
        }
    }
}
