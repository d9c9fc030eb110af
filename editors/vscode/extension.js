// The rsx extension: the grammar and language configuration are declared
// in package.json; this starts the language server, `rsx lsp`, for .rsx
// and plain Rascal documents, from the `rsx.server.path` setting (default:
// `rsx` on PATH), and restarts it when that setting changes.
// It also contributes the debugger type `rsx`: VS Code starts `rsx dap`
// (the same binary) as the debug adapter, and F5 on an .rsx file with no
// launch.json debugs that file.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function serverOptions() {
  const command = vscode.workspace.getConfiguration("rsx").get("server.path") || "rsx";
  return { command, args: ["lsp"] };
}

async function start() {
  if (!vscode.workspace.getConfiguration("rsx").get("server.enable", true)) {
    return;
  }
  client = new LanguageClient("rsx", "rsx language server", serverOptions(), {
    documentSelector: [
      { scheme: "file", language: "rsx" },
      { scheme: "untitled", language: "rsx" },
      { scheme: "file", language: "rascal" },
    ],
  });
  try {
    await client.start();
  } catch (err) {
    vscode.window.showErrorMessage(
      `rsx: cannot start \`${serverOptions().command} lsp\` (${err}). Set "rsx.server.path" to the rsx binary.`
    );
  }
}

async function stop() {
  if (client) {
    const c = client;
    client = undefined;
    await c.stop();
  }
}

// The debug adapter: `rsx dap` over stdio.
class DebugAdapterFactory {
  createDebugAdapterDescriptor() {
    return new vscode.DebugAdapterExecutable(serverOptions().command, ["dap"]);
  }
}

// F5 with no launch.json: debug the .rsx file in the editor.
class DebugConfigurations {
  resolveDebugConfiguration(folder, config) {
    if (!config.type && !config.request && !config.name) {
      const editor = vscode.window.activeTextEditor;
      if (editor && editor.document.languageId === "rsx") {
        config.type = "rsx";
        config.request = "launch";
        config.name = "Debug the current file";
        config.program = "${file}";
      }
    }
    if (!config.program) {
      vscode.window.showInformationMessage("rsx: open an .rsx file to debug, or set `program` in launch.json.");
      return undefined;
    }
    return config;
  }
}

function activate(context) {
  context.subscriptions.push(
    vscode.debug.registerDebugAdapterDescriptorFactory("rsx", new DebugAdapterFactory()),
    vscode.debug.registerDebugConfigurationProvider("rsx", new DebugConfigurations())
  );
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (e) => {
      if (e.affectsConfiguration("rsx.server")) {
        await stop();
        await start();
      }
    })
  );
  return start();
}

function deactivate() {
  return stop();
}

module.exports = { activate, deactivate };
