" Vim syntax file for inbetween dope sheets (.dope); the same tokens as the TextMate grammar in
" editors/vscode/syntaxes. Install: copy editors/vim/* into ~/.vim (or ~/.config/nvim).
if exists("b:current_syntax")
  finish
endif

syn match   dopeName      "\<[A-Za-z_][A-Za-z0-9_]*\>"
syn keyword dopeDecl      film drawing drawings include skeleton control motion sequence cel camera
syn keyword dopeTimeline  key play at times length level speed amplitude mirror on
syn keyword dopeKeyword   size x rate frames background none transparent verify pen stroke closed fill
syn keyword dopeKeyword   width color colour use translate rotate about core plus minus pan tilt zoom
syn keyword dopeKeyword   from tolerance scale nodes root bone turn stretch attach blend off
syn match   dopeHold      "\<hold\>\ze\s\+\d"
syn match   dopeLaw       "\<\(ease-in-out\|ease-in\|ease-out\|ease\|linear\|constant\|smooth\)\>-\@!"
syn match   dopeLaw       "\<hold\>\(\s\+\d\)\@!"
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
