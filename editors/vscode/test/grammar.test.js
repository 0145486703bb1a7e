// Tests the TextMate grammar (../syntaxes/dope.tmLanguage.json) with the engine VS Code uses:
// every scene in scenes/ tokenizes with no text left unmatched (every non-blank character gets a
// scope besides `source.dope`), and snapshot lines get the expected scopes. Run by tests/editors.rs
// when node and node_modules are there, and always by .ci/run (after `npm ci` in this folder).
'use strict';
const fs = require('fs');
const path = require('path');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

const root = path.join(__dirname, '..', '..', '..');
const grammarPath = path.join(__dirname, '..', 'syntaxes', 'dope.tmLanguage.json');

async function loadGrammar() {
  const wasm = fs.readFileSync(path.join(path.dirname(require.resolve('vscode-oniguruma')), 'onig.wasm'));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scope) =>
      scope === 'source.dope' ? vsctm.parseRawGrammar(fs.readFileSync(grammarPath, 'utf8'), grammarPath) : null,
  });
  return registry.loadGrammar('source.dope');
}

/** Tokens of each line of `text`: [{ text, scopes }]. */
function tokenize(grammar, text) {
  let stack = vsctm.INITIAL;
  return text.split('\n').map((line) => {
    const result = grammar.tokenizeLine(line, stack);
    stack = result.ruleStack;
    return result.tokens.map((t) => ({ text: line.slice(t.startIndex, t.endIndex), scopes: t.scopes }));
  });
}

const failures = [];
function fail(message) {
  failures.push(message);
}

/** The scope (innermost) of the token that is exactly `word` on the line. */
function scopeOf(tokens, word) {
  const t = tokens.find((t) => t.text === word);
  return t ? t.scopes[t.scopes.length - 1] : `(no token "${word}": ${JSON.stringify(tokens.map((t) => t.text))})`;
}

const SNAPSHOTS = [
  {
    line: '  key 12 pendulum_left ease-in-out rotate 60 about (120, 100)',
    expect: {
      key: 'keyword.control.timeline.dope',
      '12': 'constant.numeric.dope',
      pendulum_left: 'variable.other.dope',
      'ease-in-out': 'support.function.law.dope',
      rotate: 'keyword.other.dope',
      '60': 'constant.numeric.dope',
      about: 'keyword.other.dope',
      '(': 'punctuation.section.parens.dope',
      ',': 'punctuation.separator.comma.dope',
    },
  },
  {
    line: '  fill (117, 60) (120, 56) (123, 60) color #c84',
    expect: { fill: 'keyword.other.dope', color: 'keyword.other.dope', '#c84': 'constant.other.color.rgb-value.dope' },
  },
  {
    line: '# a comment that starts with a hash and a space, #c84 inside it too',
    expect: { '#': 'punctuation.definition.comment.dope' },
    whole: 'comment.line.number-sign.dope',
  },
  {
    line: '  stroke (0, 0) (9, 9) width 1.5 color #222a # why',
    expect: { '#222a': 'constant.other.color.rgb-value.dope', '1.5': 'constant.numeric.dope', '#': 'punctuation.definition.comment.dope' },
  },
  {
    line: 'cel arm level 2 skeleton arm_rest control swing {',
    expect: { cel: 'keyword.other.declaration.dope', arm: 'entity.name.type.dope', level: 'keyword.control.timeline.dope', '{': 'punctuation.section.block.dope' },
  },
  {
    line: '  key +12 a hold  hold 4  key 20 b cubic-bezier(0.25, 0.1, 0.25, 1) // note',
    expect: { '+12': 'constant.numeric.dope', 'cubic-bezier': 'support.function.law.dope', '//': 'punctuation.definition.comment.dope' },
  },
  {
    line: 'film "a # title" { size 640x360 }',
    expect: { film: 'keyword.other.declaration.dope', '"a # title"': 'string.quoted.double.dope', '640': 'constant.numeric.dope', x: 'keyword.other.dope' },
  },
];

(async () => {
  const grammar = await loadGrammar();
  const scenes = fs.readdirSync(path.join(root, 'scenes')).filter((f) => f.endsWith('.dope')).sort();
  if (scenes.length === 0) fail('no scenes found');
  for (const name of scenes) {
    const text = fs.readFileSync(path.join(root, 'scenes', name), 'utf8');
    tokenize(grammar, text).forEach((tokens, i) => {
      for (const t of tokens) {
        if (t.scopes.length === 1 && t.text.trim() !== '') {
          fail(`scenes/${name}:${i + 1}: unmatched ${JSON.stringify(t.text)}`);
        }
      }
    });
  }
  for (const snap of SNAPSHOTS) {
    const [tokens] = tokenize(grammar, snap.line);
    for (const [word, scope] of Object.entries(snap.expect)) {
      const got = scopeOf(tokens, word);
      if (got !== scope) fail(`${JSON.stringify(snap.line)}: ${JSON.stringify(word)} is ${got}, expected ${scope}`);
    }
    if (snap.whole && !tokens.every((t) => t.scopes.includes(snap.whole))) {
      fail(`${JSON.stringify(snap.line)}: not all ${snap.whole}`);
    }
  }
  // A hash followed by hex digits never starts a comment; one followed by a space always does.
  const [colour] = tokenize(grammar, 'background #c84');
  if (colour.some((t) => t.scopes.some((s) => s.startsWith('comment')))) fail('#c84 read as a comment');
  if (failures.length) {
    console.error(failures.join('\n'));
    console.error(`grammar: ${failures.length} failure(s)`);
    process.exit(1);
  }
  console.log(`grammar: ${scenes.length} scenes tokenized with nothing unmatched, ${SNAPSHOTS.length} snapshot lines ok`);
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
