// The MBL extension: starts `mindartc lsp` on stdio and serves the embedded stdlib's
// read-only documents (`mindart-stdlib:///…`) that go to definition opens.
const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration('mbl').get('server.path') || 'mindartc';
  const server = { command, args: ['lsp'] };
  client = new LanguageClient(
    'mbl',
    'MBL language server',
    { run: server, debug: server },
    { documentSelector: [{ language: 'mbl' }, { scheme: 'mindart-stdlib' }] },
  );
  context.subscriptions.push(
    vscode.workspace.registerTextDocumentContentProvider('mindart-stdlib', {
      provideTextDocumentContent: (uri) =>
        client.sendRequest('mindart/stdlibDocument', { uri: uri.toString() }),
    }),
  );
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
