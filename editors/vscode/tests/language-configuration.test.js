// The language configuration's patterns are JavaScript regular
// expressions (VS Code builds them with `new RegExp`): they must compile,
// and indent after a line that opens a block, and back at `end`.
"use strict";

const assert = require("assert");
const config = require("../language-configuration.json");

const re = (p) => (typeof p === "string" ? new RegExp(p) : new RegExp(p.pattern, p.flags));
const increase = re(config.indentationRules.increaseIndentPattern);
const decrease = re(config.indentationRules.decreaseIndentPattern);
const foldStart = re(config.folding.markers.start);
const foldEnd = re(config.folding.markers.end);
new RegExp(config.wordPattern);

for (const line of [
  "if x > 1 then",
  "  WHILE running do",
  "for i = 1 to 3 do",
  "func area(w, h)",
  "macro Wave",
  "try",
  "else",
  "elseif x == 0 then",
  "catch e",
  "let tick = func (n)",
  "let tick = func (n)  # a counter",
]) {
  assert.ok(increase.test(line), `indents after ${JSON.stringify(line)}`);
}
for (const line of [
  "if d < 0 then move 1 to 0 end",
  "func twice(x) return 2 * x end",
  "print(x)",
  "let ending = 1",
  "# if this were code",
]) {
  assert.ok(!increase.test(line), `no indent after ${JSON.stringify(line)}`);
}
for (const line of ["end", "  END", "else", "elseif x then", "catch e"]) {
  assert.ok(decrease.test(line), `${JSON.stringify(line)} goes back`);
}
for (const line of ["endless = 1", "print(end)"]) {
  assert.ok(!decrease.test(line), `${JSON.stringify(line)} stays`);
}
assert.ok(foldStart.test("func area(w, h)") && !foldStart.test("func f() end"));
assert.ok(foldEnd.test("  end") && !foldEnd.test("  ending()"));

// The pairs: brackets and the double quote.
const pairs = config.autoClosingPairs.map((p) => p.open + p.close);
assert.deepStrictEqual(pairs, ["()", "[]", "{}", '""']);
assert.deepStrictEqual(config.comments, { lineComment: "#" });
console.log("✓ tests/language-configuration.test.js");
