//! The editor grammars, made from the vocabularies: the TextMate grammar VS Code uses
//! (`editors/vscode/syntaxes/dope.tmLanguage.json`) and Vim's syntax file (`editors/vim/syntax/dope.vim`)
//! colour exactly the keywords of [`syntax::vocabulary`](crate::syntax::vocabulary) and the laws of
//! [`model::taper::LAWS`](crate::model::taper::LAWS). `cargo run --example editor_grammars` writes both
//! files; `tests/editors.rs` fails when either differs from what this makes.
//!
//! A word that is both a keyword and a law (`hold`) is a statement before a frame count (`hold 12`) and
//! a law otherwise, as the grammar's `law_hold` reads it.

use crate::model::taper::{LAWS, law};
use crate::syntax::vocabulary::{Class, Keyword, words};

/// The keywords of a class, every spelling, without the words that are also laws.
fn keywords(class: impl Fn(Class) -> bool) -> Vec<&'static str> {
    words()
        .filter(|k| class(k.class) && law(k.word).is_none())
        .flat_map(|k: &Keyword| std::iter::once(k.word).chain(k.also.iter().copied()))
        .collect()
}

/// Words that are a keyword and a law alike (`hold`).
fn keyword_laws() -> Vec<&'static str> {
    words().filter(|k| law(k.word).is_some()).map(|k| k.word).collect()
}

/// The laws written as a word alone and not keywords, longest first so that no regex alternative
/// ends inside a longer word (`ease-in-out` before `ease-in` before `ease`).
fn word_laws() -> Vec<&'static str> {
    let mut laws: Vec<&str> = LAWS.iter().filter(|l| !l.takes_params()).map(|l| l.word).collect();
    laws.sort_by_key(|w| std::cmp::Reverse(w.len()));
    laws
}

fn param_laws() -> Vec<&'static str> {
    LAWS.iter().filter(|l| l.takes_params()).map(|l| l.word).collect()
}

/// The TextMate grammar (JSON), as `editors/vscode/syntaxes/dope.tmLanguage.json` holds it.
pub fn textmate() -> String {
    let alternatives = |words: Vec<&str>| words.join("|");
    TEXTMATE
        .replace("@DECLARES@", &alternatives(keywords(|c| c == Class::Declares)))
        .replace("@ITEMS@", &alternatives(keywords(|c| c == Class::Item)))
        .replace("@KEYWORD_LAWS@", &alternatives(keyword_laws()))
        .replace("@WORD_LAWS@", &alternatives(word_laws()))
        .replace("@PARAM_LAWS@", &alternatives(param_laws()))
        .replace("@TIMELINE@", &alternatives(keywords(|c| c == Class::Timeline)))
        .replace("@OTHER@", &alternatives(keywords(|c| c == Class::Other)))
}

/// Vim's syntax file, as `editors/vim/syntax/dope.vim` holds it.
pub fn vim() -> String {
    let alternatives = |words: Vec<&str>| words.join("\\|");
    let mut laws = word_laws();
    laws.retain(|w| !keyword_laws().contains(w));
    VIM.replace(
        "@DECLARES@",
        &syn_keyword("dopeDecl", &keywords(|c| matches!(c, Class::Declares | Class::Item))),
    )
    .replace(
        "@TIMELINE@",
        &syn_keyword("dopeTimeline", &keywords(|c| c == Class::Timeline)),
    )
    .replace("@OTHER@", &syn_keyword("dopeKeyword", &keywords(|c| c == Class::Other)))
    .replace("@KEYWORD_LAWS@", &alternatives(keyword_laws()))
    .replace("@WORD_LAWS@", &alternatives(laws))
    .replace("@PARAM_LAWS@", &alternatives(param_laws()))
}

/// `syn keyword GROUP …` lines of at most about 100 characters.
fn syn_keyword(group: &str, words: &[&str]) -> String {
    let head = format!("syn keyword {group:<13} ");
    let mut lines: Vec<String> = Vec::new();
    for word in words {
        match lines.last_mut() {
            Some(line) if line.len() + 1 + word.len() <= 100 => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(format!("{head}{word}")),
        }
    }
    lines.join("\n")
}

const TEXTMATE: &str = r##"{
  "$schema": "https://raw.githubusercontent.com/martinring/tmlanguage/master/tmlanguage.json",
  "name": "Dope sheet",
  "scopeName": "source.dope",
  "fileTypes": ["dope"],
  "comment": "The dope sheet language of inbetween (grammar/dope.pest). Generated from src/syntax/vocabulary.rs and src/model/taper.rs by `cargo run --example editor_grammars`: edit those, not this file. A comment starts with `#` followed by a space, a tab, another `#` or the line's end, or with `//`; so `#c84` is a colour.",
  "patterns": [
    { "include": "#comment" },
    { "include": "#string" },
    { "include": "#color" },
    { "include": "#declaration" },
    { "include": "#law" },
    { "include": "#keyword" },
    { "include": "#size" },
    { "include": "#number" },
    { "include": "#name" },
    { "include": "#punctuation" }
  ],
  "repository": {
    "comment": {
      "patterns": [
        {
          "name": "comment.line.number-sign.dope",
          "match": "(#)(?=[ \\t#]|$).*$",
          "captures": { "1": { "name": "punctuation.definition.comment.dope" } }
        },
        {
          "name": "comment.line.double-slash.dope",
          "match": "(//).*$",
          "captures": { "1": { "name": "punctuation.definition.comment.dope" } }
        }
      ]
    },
    "string": {
      "name": "string.quoted.double.dope",
      "match": "\"[^\"\\n]*\"?"
    },
    "color": {
      "name": "constant.other.color.rgb-value.dope",
      "match": "#[0-9A-Fa-f]+(?![A-Za-z0-9_])"
    },
    "declaration": {
      "patterns": [
        {
          "match": "\\b(@DECLARES@)\\s+([A-Za-z_][A-Za-z0-9_]*)",
          "captures": {
            "1": { "name": "keyword.other.declaration.dope" },
            "2": { "name": "entity.name.type.dope" }
          }
        },
        { "name": "keyword.other.declaration.dope", "match": "\\b(@ITEMS@)\\b" }
      ]
    },
    "law": {
      "patterns": [
        { "name": "keyword.control.hold.dope", "match": "\\b(@KEYWORD_LAWS@)(?=\\s+\\d)" },
        {
          "name": "support.function.law.dope",
          "match": "\\b(@WORD_LAWS@)(?![A-Za-z0-9_-])"
        },
        { "name": "support.function.law.dope", "match": "\\b(@PARAM_LAWS@)(?=\\s*\\()" }
      ]
    },
    "keyword": {
      "patterns": [
        {
          "name": "keyword.control.timeline.dope",
          "match": "\\b(@TIMELINE@)\\b"
        },
        {
          "name": "keyword.other.dope",
          "match": "\\b(@OTHER@)\\b"
        }
      ]
    },
    "size": {
      "match": "\\b(\\d+)(x)(\\d+)\\b",
      "captures": {
        "1": { "name": "constant.numeric.dope" },
        "2": { "name": "keyword.other.dope" },
        "3": { "name": "constant.numeric.dope" }
      }
    },
    "number": {
      "name": "constant.numeric.dope",
      "match": "[-+]?(?:\\d+(?:\\.\\d*)?|\\.\\d+)(?![A-Za-z_])"
    },
    "name": {
      "name": "variable.other.dope",
      "match": "[A-Za-z_][A-Za-z0-9_]*"
    },
    "punctuation": {
      "patterns": [
        { "name": "punctuation.section.block.dope", "match": "[{}]" },
        { "name": "punctuation.section.parens.dope", "match": "[()]" },
        { "name": "punctuation.separator.comma.dope", "match": "," }
      ]
    }
  }
}
"##;

const VIM: &str = r##"" Vim syntax file for inbetween dope sheets (.dope); the same tokens as the TextMate grammar in
" editors/vscode/syntaxes. Generated from src/syntax/vocabulary.rs and src/model/taper.rs by
" `cargo run --example editor_grammars`: edit those, not this file.
" Install: copy editors/vim/* into ~/.vim (or ~/.config/nvim).
if exists("b:current_syntax")
  finish
endif

syn match   dopeName      "\<[A-Za-z_][A-Za-z0-9_]*\>"
@DECLARES@
@TIMELINE@
@OTHER@
syn match   dopeHold      "\<\(@KEYWORD_LAWS@\)\>\ze\s\+\d"
syn match   dopeLaw       "\<\(@WORD_LAWS@\)\>-\@!"
syn match   dopeLaw       "\<\(@KEYWORD_LAWS@\)\>\(\s\+\d\)\@!"
syn match   dopeLaw       "\<\(@PARAM_LAWS@\)\ze\s*("
syn match   dopeNumber    "[-+]\=\(\d\+\(\.\d*\)\=\|\.\d\+\)"
syn match   dopeColor     "#\x\+\>"
syn region  dopeString    start=+"+ end=+"+ oneline
" A comment: `#` followed by a space, a tab, another `#` or the line's end; or `//`.
syn match   dopeComment   "#\([ \t#].*\)\=$"
syn match   dopeComment   "//.*$"

hi def link dopeDecl      Structure
hi def link dopeTimeline  Statement
hi def link dopeKeyword   Keyword
hi def link dopeHold      Statement
hi def link dopeLaw       Function
hi def link dopeNumber    Number
hi def link dopeColor     Constant
hi def link dopeString    String
hi def link dopeComment   Comment
hi def link dopeName      Identifier

let b:current_syntax = "dope"
"##;
