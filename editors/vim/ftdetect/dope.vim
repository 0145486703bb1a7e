" .dope files are inbetween dope sheets; `gq`-free formatting goes through `inbetween fmt -`.
autocmd BufRead,BufNewFile *.dope setfiletype dope | setlocal commentstring=#\ %s formatprg=inbetween\ fmt\ -
