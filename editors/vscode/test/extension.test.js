// The extension's "Inbetween: Preview" command and cursor notifications, with `vscode` and the
// language client stood in for (run by tests/editors.rs and .ci/run; needs nothing installed): the
// command asks the server for `inbetween.preview` of the active document and opens the URL it answers;
// each selection change of a previewed document sends `inbetween/cursor` with the cursor's position.
'use strict';
const assert = require('assert');
const Module = require('module');
const path = require('path');

const sent = { requests: [], notifications: [], opened: [], messages: [] };
const commands = {};
let onSelection;
const document = { languageId: 'dope', uri: { toString: () => 'file:///films/walk.dope' } };
const vscode = {
  workspace: {
    getConfiguration: () => ({ get: () => process.execPath }),
    onDidCloseTextDocument: () => ({ dispose() {} }),
  },
  window: {
    activeTextEditor: { document },
    showInformationMessage: (m) => sent.messages.push(m),
    showErrorMessage: (m) => sent.messages.push(m),
    onDidChangeTextEditorSelection: (f) => {
      onSelection = f;
      return { dispose() {} };
    },
  },
  commands: {
    registerCommand: (name, f) => {
      commands[name] = f;
      return { dispose() {} };
    },
  },
  env: { openExternal: async (uri) => sent.opened.push(uri.value) },
  Uri: { parse: (value) => ({ value }) },
};
class LanguageClient {
  constructor(id, name, server) {
    assert.deepStrictEqual(server.args, ['lsp']);
  }
  start() {}
  stop() {}
  async sendRequest(method, params) {
    sent.requests.push({ method, params });
    return 'http://127.0.0.1:40123/';
  }
  sendNotification(method, params) {
    sent.notifications.push({ method, params });
  }
}
const load = Module._load;
Module._load = function (request, ...rest) {
  if (request === 'vscode') return vscode;
  if (request === 'vscode-languageclient/node') return { LanguageClient };
  return load.call(this, request, ...rest);
};

(async () => {
  const extension = require(path.join(__dirname, '..', 'extension.js'));
  const subscriptions = [];
  extension.activate({ subscriptions });
  const selection = (line, character) =>
    onSelection({ textEditor: { document }, selections: [{ active: { line, character } }] });
  // Before a preview, the cursor is nobody's business.
  selection(3, 1);
  assert.strictEqual(sent.notifications.length, 0);

  const url = await commands['inbetween.showPreview']();
  assert.strictEqual(url, 'http://127.0.0.1:40123/');
  assert.deepStrictEqual(sent.requests, [
    {
      method: 'workspace/executeCommand',
      params: { command: 'inbetween.preview', arguments: ['file:///films/walk.dope'] },
    },
  ]);
  assert.deepStrictEqual(sent.opened, ['http://127.0.0.1:40123/']);

  selection(7, 4);
  assert.deepStrictEqual(sent.notifications, [
    {
      method: 'inbetween/cursor',
      params: { textDocument: { uri: 'file:///films/walk.dope' }, position: { line: 7, character: 4 } },
    },
  ]);

  // Another language's editor: no preview, a word why.
  vscode.window.activeTextEditor = { document: { languageId: 'plaintext', uri: document.uri } };
  assert.strictEqual(await commands['inbetween.showPreview'](), undefined);
  assert.strictEqual(sent.messages.length, 1);
  console.log('extension: preview command and cursor notifications ok');
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
