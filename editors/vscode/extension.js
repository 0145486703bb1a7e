// The dope sheet extension: highlighting comes from the TextMate grammar; this starts the language
// server (`inbetween lsp`) for diagnostics, navigation, hover, completion, outline and formatting,
// when the `inbetween` binary is on the PATH (or at the `inbetween.path` setting). The command
// "Inbetween: Preview" asks the server to serve the film of the document's unsaved text
// (`inbetween.preview`) and opens the page in the browser; then the cursor's position is sent on each
// selection change (`inbetween/cursor`), so the preview seeks to the key under it, and a click in the
// page shows its stroke here (the server's `window/showDocument`, which the client handles).
const fs = require('fs');
const path = require('path');
const vscode = require('vscode');

let client;

/** The inbetween binary: the setting, else the first on the PATH. */
function findServer() {
  const configured = vscode.workspace.getConfiguration('inbetween').get('path');
  if (configured) {
    return fs.existsSync(configured) ? configured : undefined;
  }
  const names = process.platform === 'win32' ? ['inbetween.exe'] : ['inbetween'];
  for (const dir of (process.env.PATH || '').split(path.delimiter)) {
    for (const name of names) {
      const candidate = path.join(dir, name);
      if (fs.existsSync(candidate)) {
        return candidate;
      }
    }
  }
  return undefined;
}

function activate(context) {
  const command = findServer();
  if (!command) {
    vscode.window.showInformationMessage(
      'inbetween is not on the PATH: .dope files are highlighted, but not checked. ' +
        'Install it with `cargo install --path .` in the inbetween repository.'
    );
    return;
  }
  const { LanguageClient } = require('vscode-languageclient/node');
  client = new LanguageClient(
    'inbetween',
    'inbetween',
    { command, args: ['lsp'] },
    { documentSelector: [{ scheme: 'file', language: 'dope' }] }
  );
  client.start();
  context.subscriptions.push({ dispose: () => client && client.stop() });
  const previewed = new Set();
  context.subscriptions.push(
    vscode.commands.registerCommand('inbetween.showPreview', async () => {
      const editor = vscode.window.activeTextEditor;
      if (!editor || editor.document.languageId !== 'dope') {
        vscode.window.showInformationMessage('Open a .dope scene to preview it.');
        return undefined;
      }
      const uri = editor.document.uri.toString();
      let url;
      try {
        url = await client.sendRequest('workspace/executeCommand', {
          command: 'inbetween.preview',
          arguments: [uri],
        });
      } catch (e) {
        vscode.window.showErrorMessage(`inbetween: no preview: ${e.message || e}`);
        return undefined;
      }
      previewed.add(uri);
      // The page forbids framing (its Content-Security-Policy), so it opens in the browser.
      await vscode.env.openExternal(vscode.Uri.parse(url));
      return url;
    }),
    vscode.window.onDidChangeTextEditorSelection((e) => {
      const uri = e.textEditor.document.uri.toString();
      if (!previewed.has(uri) || e.selections.length === 0) {
        return;
      }
      const { line, character } = e.selections[0].active;
      client.sendNotification('inbetween/cursor', { textDocument: { uri }, position: { line, character } });
    }),
    vscode.workspace.onDidCloseTextDocument((document) => previewed.delete(document.uri.toString()))
  );
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
