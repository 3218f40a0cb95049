// Validates .glb files with the Khronos glTF validator (npm package gltf-validator), and reads
// each file's node list itself (not through EditRoom's reader) against the scene it came from.
// Usage: NODE_PATH=DIR/node_modules node tests/gltf/validate.js FILE.glb=SCENE.room.json...
// Prints one summary line per file (errors, warnings, infos, the first messages, draw calls)
// and exits 1 when any file has an error or a warning, or its nodes are not the scene's: a
// floor, the walls, and one node with a mesh per object and per door or window, by id.
const fs = require('fs');
const validator = require('gltf-validator');

// The JSON chunk of a .glb (header 12 bytes, then a chunk of type JSON).
function glbJson(bytes) {
  const len = bytes.readUInt32LE(12);
  if (bytes.readUInt32LE(16) !== 0x4e4f534a) throw new Error('the first chunk is not JSON');
  return JSON.parse(bytes.subarray(20, 20 + len).toString('utf8'));
}

function nodeProblems(gltf, scene) {
  const names = (gltf.nodes || []).filter(n => n.mesh !== undefined).map(n => n.name);
  const want = ['floor', 'walls', ...scene.objects.map(o => o.id), ...((scene.room.openings || []).map(o => o.id))];
  const count = (list, x) => list.filter(y => y === x).length;
  const problems = want.filter(id => count(names, id) !== 1).map(id => `${count(names, id)} mesh nodes named ${id}`);
  problems.push(...names.filter(n => !want.includes(n)).map(n => `a mesh node ${n} the scene does not have`));
  return { problems, meshNodes: names.length, expected: want.length };
}

async function main() {
  let failed = false;
  for (const arg of process.argv.slice(2)) {
    const [path, scenePath] = arg.split('=');
    const bytes = fs.readFileSync(path);
    const report = await validator.validateBytes(new Uint8Array(bytes), { maxIssues: 50 });
    const i = report.issues;
    const shown = i.messages.slice(0, 5).map(m => `${m.code} ${m.pointer || ''}: ${m.message}`).join('; ');
    const draws = report.info ? report.info.drawCallCount : 0;
    const nodes = nodeProblems(glbJson(bytes), JSON.parse(fs.readFileSync(scenePath, 'utf8')));
    console.log(`${path}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints, ${draws} draw calls, ${nodes.meshNodes} mesh nodes of ${nodes.expected}${shown ? ' (' + shown + ')' : ''}`);
    for (const p of nodes.problems) console.log(`  ${p}`);
    if (i.numErrors > 0 || i.numWarnings > 0 || nodes.problems.length > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
}
main().catch(e => { console.error(e.message || e); process.exit(2); });
