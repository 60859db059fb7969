// The repository's Dockerfile as stages of instructions (parsed by
// dockerfile-ast, the parser dockerfile-utils lints with).
import { loadTool, readRepoFile } from "./tools.mjs";

const { DockerfileParser } = await loadTool("dockerfile-ast");

// parseDockerfile returns {text, stages: [{name, image, instructions}]}; each
// instruction is {keyword, args (the argument text, continuations joined),
// words (its arguments), flags: {name: value}, line (1-based)}.
export function parseDockerfile(text = readRepoFile("Dockerfile")) {
  const stages = [];
  for (const instruction of DockerfileParser.parse(text).getInstructions()) {
    const flags = {};
    for (const flag of instruction.getFlags ? instruction.getFlags() : []) {
      flags[flag.getName()] = flag.getValue();
    }
    const entry = {
      keyword: instruction.getKeyword(),
      args: instruction.getArgumentsContent() ?? "",
      words: instruction.getArguments().map((a) => a.getValue()),
      flags,
      line: instruction.getRange().start.line + 1,
    };
    if (entry.keyword === "FROM") {
      stages.push({ name: instruction.getBuildStage(), image: instruction.getImage(), instructions: [] });
    }
    if (stages.length === 0) continue;  // ARGs before the first FROM
    stages.at(-1).instructions.push(entry);
  }
  return { text, stages };
}

export function instructionsOf(stage, keyword) {
  return stage.instructions.filter((i) => i.keyword === keyword);
}

// aptInstallPackages returns the packages of every `apt-get install` in the
// stage's RUN instructions (options such as -y dropped).
export function aptInstallPackages(stage) {
  const packages = [];
  for (const run of instructionsOf(stage, "RUN")) {
    for (const command of run.args.split(/&&|;|\|\|/)) {
      const words = command.trim().split(/\s+/);
      const at = words.findIndex((w, i) => w === "install" && words[i - 1] === "apt-get");
      if (at < 0) continue;
      packages.push(...words.slice(at + 1).filter((w) => w && !w.startsWith("-")));
    }
  }
  return packages;
}

// execForm parses a JSON-array (exec form) argument list; null for shell form.
export function execForm(args) {
  try {
    const argv = JSON.parse(args);
    return Array.isArray(argv) && argv.every((a) => typeof a === "string") ? argv : null;
  } catch {
    return null;
  }
}
