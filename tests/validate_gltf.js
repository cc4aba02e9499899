// Runs the Khronos glTF validator (npm gltf-validator, installed by scripts/deps.sh into
// /usr/local/lib/xylo-node) on one .glb and prints its report's counts: errors warnings infos.
const fs = require('fs');
const validator = require('/usr/local/lib/xylo-node/node_modules/gltf-validator');
const bytes = new Uint8Array(fs.readFileSync(process.argv[2]));
validator.validateBytes(bytes).then((report) => {
  const i = report.issues;
  console.log(i.numErrors, i.numWarnings, i.numInfos);
  for (const m of i.messages) if (m.severity <= 1) console.error(m.code + ' ' + m.pointer + ': ' + m.message);
  const used = (report.info && report.info.extensionsUsed) || [];
  console.log('extensions ' + used.join(','));
}, (error) => { console.error(error); process.exit(2); });
