"""Issue 14's done-when, enforced: the future-work techniques' names (`spotlights`,
`pointlights`, `specular`) appear in tessera's *code* only in their own module and shader folder,
the registry, and the scene format (scene/, assets/: the bake and the model loaders read
`specular_color` and specular maps from files). Comments and docstrings may name them (they are
documentation); code that names one elsewhere is a technique's knowledge in the wrong place.

The check reads code with comments and docstrings removed (Python by its tokens, GLSL by its
comment syntax), so a sentence in a docstring passes and a string or identifier in code fails."""

import io
import re
import tokenize
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src" / "tessera"
NAMES = re.compile(r"spotlights|pointlights|specular")
OWNERS = ("specular", "pointlights", "spotlights")
SCENE_FORMAT = ("scene/", "assets/")
# pbr's BRDF has a diffuse and a *specular* lobe (glTF 2.0 Appendix B's words): the physics term,
# not the technique, in pbr's own files alone.
PHYSICS_TERM = {"passes/pbr.py": "specular", "shaders/pbr/pbr.glsl": "specular"}


def allowed(relative: str) -> bool:
    if relative in ("passes/registry.py",) or relative.startswith(SCENE_FORMAT):
        return True
    return any(relative in (f"passes/{name}.py",) or relative.startswith(f"shaders/{name}/") for name in OWNERS)


def python_code(text: str) -> str:
    """The source without comments and docstrings (a string that is a statement by itself)."""
    kept = []
    tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
    statement_start = True
    for index, token in enumerate(tokens):
        if token.type in (tokenize.COMMENT, tokenize.NL):
            continue
        if token.type in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT):
            statement_start = True
            kept.append("\n")
            continue
        following = next((t for t in tokens[index + 1:] if t.type not in (tokenize.COMMENT, tokenize.NL)), None)
        docstring = (token.type == tokenize.STRING and statement_start
                     and (following is None or following.type in (tokenize.NEWLINE, tokenize.ENDMARKER)))
        statement_start = False
        if not docstring:
            kept.append(token.string)
    return " ".join(kept)


def glsl_code(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def code_of(path: Path) -> str:
    text = path.read_text(encoding="utf-8")
    return python_code(text) if path.suffix == ".py" else glsl_code(text)


def offenders(root: Path) -> list[str]:
    found = []
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".py", ".glsl", ".vert", ".frag", ".tesc", ".tese", ".geom") or "__pycache__" in path.parts:
            continue
        relative = path.relative_to(root).as_posix()
        if allowed(relative):
            continue
        code = code_of(path)
        exempt = {PHYSICS_TERM[relative]} if relative in PHYSICS_TERM else set()
        for line in code.splitlines():
            if set(NAMES.findall(line)) - exempt:
                found.append(f"{relative}: {line.strip()[:120]}")
    return found


def test_future_technique_names_appear_in_code_only_where_they_belong():
    assert offenders(SRC) == []


def test_the_rule_catches_a_name_in_code_and_lets_comments_pass(tmp_path):
    """The check itself: a renderer branching on a name is caught, the same words in a comment or
    docstring are not, and the owner's own module may name itself."""
    (tmp_path / "passes").mkdir()
    (tmp_path / "renderer.py").write_text('"""Lights: specular, pointlights."""\n'
                                          "# spotlights have shadow maps\n"
                                          "def draw(frame):\n"
                                          '    """Also specular here."""\n'
                                          '    if frame.technique("spotlights"):\n'
                                          "        pass\n")
    (tmp_path / "passes" / "specular.py").write_text('NAME = "specular"\n')
    (tmp_path / "lit.frag").write_text("// specular response\nvec3 c = specular_response(s);\n")
    assert offenders(tmp_path) == ["lit.frag: vec3 c = specular_response(s);",
                                   'renderer.py: if frame . technique ( "spotlights" ) :']
