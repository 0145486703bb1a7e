// The dope sheet extension: highlighting comes from the TextMate grammar; this starts the language
// server (`inbetween lsp`) for diagnostics, navigation, hover, completion, outline and formatting,
// when the `inbetween` binary is on the PATH (or at the `inbetween.path` setting).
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
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
