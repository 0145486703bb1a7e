" Vim syntax file for inbetween dope sheets (.dope); the same tokens as the TextMate grammar in
" editors/vscode/syntaxes. Generated from src/syntax/vocabulary.rs and src/model/taper.rs by
" `cargo run --example editor_grammars`: edit those, not this file.
" Install: copy editors/vim/* into ~/.vim (or ~/.config/nvim).
if exists("b:current_syntax")
  finish
endif

syn match   dopeName      "\<[A-Za-z_][A-Za-z0-9_]*\>"
syn keyword dopeDecl      film include sound drawings drawing skeleton control motion sequence cel
syn keyword dopeDecl      camera
syn keyword dopeTimeline  length level key play lipsync at times on speed amplitude mirror
syn keyword dopeKeyword   size x rate frames background none transparent verify audio gain trim from
syn keyword dopeKeyword   tolerance scale pen stroke closed fill width color colour use translate
syn keyword dopeKeyword   core plus minus attach rotate about pan tilt zoom off blend nodes root
syn keyword dopeKeyword   bone turn stretch joints positions
syn match   dopeHold      "\<\(hold\)\>\ze\s\+\d"
syn match   dopeLaw       "\<\(ease-in-out\|ease-out\|constant\|ease-in\|linear\|smooth\|ease\)\>-\@!"
syn match   dopeLaw       "\<\(hold\)\>\(\s\+\d\)\@!"
syn match   dopeLaw       "\<\(cubic-bezier\|steps\)\ze\s*("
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
