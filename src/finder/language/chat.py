"""Closed classes of chat-style English the query reader (``finder.language.normalize``) knows.

Small hand-kept tables, not a model of any one wording: each is a closed class of English (or of
its text-speak), so a list is the honest resource.

- ``TEXT_SPEAK``: texting spellings and apostrophe-less contractions -> their words ("ur" ->
  "your", "gonna" -> "going to", "isnt" -> "is not", "wheres" -> "where is"). Apostrophe
  contractions ("isn't", "where'd", "the lamp's") are the grammar's (``plan.grammar.expand_contractions``);
- ``HESITATIONS``: sounds that are never words of a description ("erm", "um", "uh"), dropped anywhere;
- ``OPENER_WORDS`` / ``OPENER_PHRASES``: discourse openers dropped at the start of a query ("ok
  so", "one sec", "hey"); ``COMMA_OPENERS`` only when a comma follows ("right, the lamp", "look, ...":
  "right of the sofa" and "look for" are content); and a lead-in of at most ``COLON_LEAD_WORDS``
  words closed by a colon ("quick question:", "task:") when no category word is in it;
- ``CHATTER_WORDS`` / ``CHATTER_PHRASES``: sign-offs dropped at the end ("cheers", "thanks a lot",
  "if you can"; not "please", which the parser already skips anywhere);
- ``REPAIR_PHRASES`` / ``REPAIR_WORDS``: a speaker's correction of what they just said ("the lamp,
  no wait, the vase", "the cup, sorry, I mean the mug"): what follows replaces the object (or, when
  it opens with a relation, the place) said before it (``finder.plan.parse``); a single word only
  after a comma ("the lamp, actually the vase"; "actually on the desk" is no correction);
- ``HEDGES``: a sentence's opening words of doubt ("I think it was on the dresser", "probably by
  the door", "maybe in the kitchen"): dropped at the start of every sentence (``finder.plan.parse``);
- ``FALLBACK_MARKERS``: a second place offered in case the first is wrong ("on the desk, or if
  not there by the bed", "otherwise", "failing that", "; if it's not there, check the table"):
  read as "or" (``fallbacks``), the two places alternatives;
- ``DENIAL_WORDS``: a place said, then denied ("it should be on the sofa but it isn't", "usually
  on the hook but not today"): the place is read as "not" it (``denials``);
- ``FUNCTION_WORDS``: pronouns, prepositions, conjunctions, auxiliaries and other closed-class
  words WordNet (nouns, verbs, adjectives, adverbs only) does not list; the spelling corrector
  (``finder.language.spelling``) treats them as known and may correct to them.
"""

from __future__ import annotations

TEXT_SPEAK: dict[str, str] = {
    "u": "you",
    "ya": "you",
    "da": "the",  # "find da sofa"
    "cn": "can",
    "cud": "could",
    "wat": "what",
    "wot": "what",
    "whr": "where",
    "fnd": "find",
    "ur": "your",
    "yr": "your",
    "r": "are",
    "pls": "please",
    "sry": "sorry",
    "srry": "sorry",
    "soz": "sorry",
    "tysm": "thanks",
    "plz": "please",
    "plse": "please",
    "thx": "thanks",
    "thnx": "thanks",
    "ty": "thanks",
    "gonna": "going to",
    "wanna": "want to",
    "gotta": "got to",
    "lemme": "let me",
    "gimme": "give me",
    "dunno": "do not know",
    "idk": "i do not know",
    "cuz": "because",
    "coz": "because",
    "bc": "because",
    "b4": "before",
    "nxt": "next",
    "thru": "through",
    "tho": "though",
    "abt": "about",
    "bout": "about",
    "prob": "probably",
    "probs": "probably",
    "prolly": "probably",
    "smth": "something",
    "sth": "something",
    "kinda": "kind of",
    "sorta": "sort of",
    "outta": "out of",
    "lil": "little",
    "nr": "near",
    "nvm": "never mind",
    "rn": "now",
    "wheres": "where is",
    "whered": "where did",
    "whats": "what is",
    "thats": "that is",
    "theres": "there is",
    "dont": "do not",
    "doesnt": "does not",
    "didnt": "did not",
    "isnt": "is not",
    "arent": "are not",
    "wasnt": "was not",
    "werent": "were not",
    "cant": "can not",
    "couldnt": "could not",
    "wouldnt": "would not",
    "shouldnt": "should not",
    "havent": "have not",
    "hasnt": "has not",
    "aint": "is not",
    "ive": "i have",
    "youre": "you are",
    "theyre": "they are",
}
HESITATIONS = frozenset(
    {"um", "umm", "ummm", "erm", "errm", "uh", "uhh", "uhm", "er", "hmm", "hmmm", "hm", "mm", "mmm"}
)
OPENER_WORDS = frozenset(
    {
        *HESITATIONS,
        "ok",
        "okay",
        "okey",
        "kk",
        "so",
        "well",
        "alright",
        "alrighty",
        "hey",
        "hi",
        "hiya",
        "hello",
        "yo",
        "oi",
        "listen",
        "anyway",
        "anyways",
        "actually",
        "basically",
        "honestly",
        "sorry",
        "oh",
        "ah",
        "yeah",
        "yes",
        "yep",
        "cool",
        "great",
        "wait",
        "also",
        "and",  # "oh and the lamp": a leading conjunction joins the query to talk before it
        # interjections of surprise or annoyance: "omg where did i put my laptop"
        "omg",
        "ugh",
        "argh",
        "oops",
        "whoops",
        "gosh",
        "jeez",
        "damn",
        "dang",
        "lol",
    }
)
COMMA_OPENERS = frozenset({"right", "look", "now", "then", "like", "sorry"})  # "sorry, the vase on the shelf"
# a greeting may name whom it greets before a comma ("hey robot,", "ok finder,"): no description
GREETINGS = frozenset({"hey", "hi", "hiya", "hello", "yo", "oi", "ok", "okay"})
ADDRESS_WORDS = 2  # the longest name of the one greeted
COLON_LEAD_WORDS = 3
CHAT_PIECE_WORDS = 4  # the longest last piece after a comma read as chat ("thanks a lot mate")
OPENER_PHRASES: tuple[tuple[str, ...], ...] = (
    ("one", "sec"),
    ("one", "second"),
    ("just", "a", "sec"),
    ("just", "a", "second"),
    ("hang", "on"),
    ("hold", "on"),
    ("quick", "question"),
    ("excuse", "me"),
    ("all", "right"),
    ("right", "so"),
    ("right", "then"),
    ("so", "yeah"),
    ("hey", "there"),
    ("hi", "there"),
    ("hello", "there"),
    ("good", "morning"),
    ("good", "evening"),
    ("by", "the", "way"),
    ("btw",),
)
CHATTER_WORDS = frozenset(
    {
        "cheers",
        "thanks",
        "thank",
        "thx",
        "thnx",
        "ty",
        "ta",
        "mate",
        "pal",
        "buddy",
        "bud",
        "dude",
        "lol",
        "haha",
        "xx",
        "xo",
        "asap",
        "appreciated",
    }
)
CHATTER_PHRASES: tuple[tuple[str, ...], ...] = (
    ("thank", "you"),
    ("thank", "u"),
    ("thanks", "a", "lot"),
    ("thanks", "so", "much"),
    ("thank", "you", "so", "much"),
    ("thank", "you", "very", "much"),
    ("many", "thanks"),
    ("much", "appreciated"),
    ("in", "advance"),
    *(("if", "you", *v) for v in [("can",), ("could",), ("have", "time"), ("get", "a", "chance")]),
    *(("if", "you", *v, "mind") for v in [("don't",), ("dont",), ("do", "not"), ("wouldn't",), ("wouldnt",)]),
    ("if", "possible"),
    ("when", "you", "can"),
    ("when", "you", "get", "a", "chance"),
    ("ta", "very", "much"),
)
REPAIR_PHRASES: tuple[tuple[str, ...], ...] = (
    ("no", "wait"),
    ("wait", "no"),
    ("no", "sorry"),
    ("sorry", "no"),
    ("no", "actually"),
    ("actually", "no"),
    ("i", "mean"),
    ("i", "meant"),
    ("or", "rather"),
    ("scratch", "that"),
    ("never", "mind"),
    ("make", "that"),
    ("not", "that", "one"),
)
HEDGES: tuple[tuple[str, ...], ...] = (
    *(("i", v) for v in ("think", "believe", "guess", "reckon", "suppose", "suspect")),
    *((*i, *v, "sure") for i in (("i", "m"), ("i",)) for v in ((), ("fairly",), ("pretty",), ("quite",))),
    ("pretty", "sure"),
    ("fairly", "sure"),
    ("probably",),
    ("maybe",),
    ("perhaps",),
    ("possibly",),
)
REPAIR_WORDS = frozenset({"sorry", "actually", "oops", "rather", "correction", "wait", "no"})
FUNCTION_WORDS = frozenset(
    """
    i me my mine myself we us our ours ourselves you your yours yourself yourselves he him his himself
    she her hers herself it its itself they them their theirs themselves one ones someone somebody
    anyone anybody everyone everything something anything nothing nobody
    a an the this that these those some any each every either neither both all no none such
    what which who whom whose where when why how whether
    am is are was were be been being have has had having do does did doing done
    can could will would shall should may might must ought
    and or but nor so yet if then than because since unless while whereas though although as
    of in on at by for with without to from into onto upon off out over under above below beneath
    underneath behind beside besides between among amongst around about against along across through
    throughout toward towards near nearby next inside outside within beyond past via per atop
    not never very too also just only even still already again here there now please else
    """.split()
)
# "other" and its forms: pronouns and determiners too, but kept apart from ``FUNCTION_WORDS`` so
# the spelling corrector may still correct to them ("othher" -> other)
OTHER_WORDS = frozenset({"other", "others", "another"})


# a second place offered in case the first is wrong: each is read as "or" (``fallbacks``); the
# single words only after a comma, "or" or a sentence mark ("something else" is no fallback)
FALLBACK_MARKERS: tuple[tuple[str, ...], ...] = (("failing", "that"), ("or", "else"), ("otherwise",), ("else",))
# "if not", "if it's not there", "if they aren't here", "if not then": "if", a pronoun and a verb
# at will, "not", a place adverb at will
_IF_PRONOUNS = frozenset({"it", "they", "that", "this", "its", "s"})
_IF_VERBS = frozenset({"is", "are", "s", "was", "were"})
_IF_PLACES = frozenset({"there", "here", "then"})
FALLBACK_LEADS = frozenset({",", ".", "or", "and"})  # dropped before the marker: "..., or if not there"
# dropped after it: "if not there, check the table", "otherwise try the shelf", "if not then on the table"
FALLBACK_TRAILS = frozenset({",", "then", "try", "check", "look", "see", "maybe", "perhaps", "probably"})


def _if_not(tokens: list[str], i: int) -> int:
    """The length of an "if ... not ..." fallback at ``i`` ("if not", "if it is not there"), 0 for none."""
    if tokens[i] != "if":
        return 0
    j = i + 1
    j += j < len(tokens) and tokens[j] in _IF_PRONOUNS
    j += j < len(tokens) and tokens[j] in _IF_VERBS
    if j >= len(tokens) or tokens[j] != "not":
        return 0
    j += 1
    j += j < len(tokens) and tokens[j] in _IF_PLACES
    return j - i


def _then_after(tokens: list[str], j: int) -> int | None:
    """Where the "then" of "if it's not <place> then <place>" stands: a place said at ``j`` (no
    place adverb: "if not there, then ..." is the other fallback) and a "then" before the sentence
    ends; None otherwise."""
    if j >= len(tokens) or tokens[j] in FALLBACK_TRAILS or tokens[j - 1] in _IF_PLACES:
        return None
    for k in range(j + 1, len(tokens)):
        if tokens[k] in {".", "?", "!"}:
            return None
        if tokens[k] == "then":
            return k
    return None


def fallbacks(tokens: list[str], one_before: frozenset[str] = frozenset()) -> list[str]:
    """The tokens with each fallback marker (``FALLBACK_MARKERS``, "if ... not ...") read as "or":
    "the lamp on the desk, or if not there the one by the bed" -> "the lamp on the desk or by the
    bed". After an "or", "the one" before one of ``one_before`` (the words a place starts with) is
    the target said again and goes."""
    out: list[str] = []
    i = 0
    while i < len(tokens):
        m = _if_not(tokens, i) or next((len(f) for f in FALLBACK_MARKERS if tuple(tokens[i : i + len(f)]) == f), 0)
        then = _then_after(tokens, i + m) if m and tokens[i] == "if" else None
        if then is not None:  # "the lamp, if it's not on the desk then on the shelf": desk or shelf
            while out and out[-1] in {",", "."}:
                out.pop()
            out += [*tokens[i + m : then], "or"]
            i = then + 1
            continue
        if m and out and (m > 1 or tokens[i] == "if" or out[-1] in FALLBACK_LEADS):
            while out and out[-1] in FALLBACK_LEADS:
                out.pop()
            i += m
            while i < len(tokens) and tokens[i] in FALLBACK_TRAILS:
                i += 1
            out.append("or")
        elif (
            out
            and out[-1] == "or"
            and tokens[i : i + 2] == ["the", "one"]
            and tokens[i + 2 : i + 3]
            and (tokens[i + 2] in one_before)
        ):
            i += 2  # "or the one by the bed": the place alone
        else:
            out.append(tokens[i])
            i += 1
    return out


# an object set against the one meant, said after it: "the pillow on the armchair rather than the one
# on the sofa" is "..., not the one on the sofa" (read by the parser as a denial of that place)
CONTRAST_MARKERS: tuple[tuple[str, ...], ...] = (
    ("rather", "than"),
    ("instead", "of"),
    ("as", "opposed", "to"),
    ("in", "place", "of"),
    ("and", "not"),
    ("but", "not"),
    ("except", "for"),
    ("except",),
    ("apart", "from"),
    ("other", "than"),
    ("aside", "from"),
    ("excluding",),
)
_CONTRASTED = frozenset(
    {"the", "a", "an", "my", "your", "his", "her", "our", "their", "that", "this", "those", "these"}
)


_PREDICATES = frozenset({"is", "are", "s", "stands", "sits", "set", "placed", "kept", "standing", "sitting", "lies"})


def _set_apart(before: list[str], after: list[str]) -> bool:
    """Whether "apart from" / "other than" after ``before`` says where the object stands (after a
    copula or a verb of position: "is apart from"), or sets it against the rest ("from the others")."""
    return bool(before) and (before[-1] in _PREDICATES or after[1:2] in (["other"], ["others"], ["rest"]))


def contrasts(tokens: list[str]) -> list[str]:
    """The tokens with each contrast marker (``CONTRAST_MARKERS``) before a determiner read as ",
    not": "the mug on the desk as opposed to the one on the table" -> "..., not the one on the
    table"; the first word of a sentence is no contrast ("rather than ..., ...")."""
    out: list[str] = []
    i = 0
    while i < len(tokens):
        m = next((len(c) for c in CONTRAST_MARKERS if tuple(tokens[i : i + len(c)]) == c), 0)
        if m and _set_apart(out, tokens[i + m : i + m + 2]):
            m = 0  # "the mug that is apart from the other mugs": where it stands, no contrast
        if m and out and out[-1] != "." and tokens[i + m : i + m + 1] and tokens[i + m] in _CONTRASTED:
            out += [",", "not"] if out[-1] != "," else ["not"]
            i += m
            continue
        out.append(tokens[i])
        i += 1
    return out


# "but it isn't (there)", "but not today": the words a denial of the place just said may hold
# after "but" and before the sentence goes on; the denial is "not" and nothing else ``denials``
DENIAL_WORDS = frozenset(
    {"it", "they", "its", "s", "is", "are", "was", "were", "not", "there", "anymore", "now", "today", "tonight"}
) | frozenset({"any", "more", "right", "at", "the", "moment", "though"})
_DENIAL_STOPS = frozenset({".", ","})


def denials(tokens: list[str], place_starts: frozenset[str]) -> list[str]:
    """The tokens with a place said and then denied read as its negation: "the remote, it should be
    on the sofa but it isn't there" -> "... be not on the sofa"; the denial ("but", a pronoun, a
    verb, "not", "there", "now", ``DENIAL_WORDS`` only) goes. The place is the last word of
    ``place_starts`` before "but" in the same sentence; without one nothing changes."""
    out = list(tokens)
    b = len(out) - 1
    while b > 0:
        if out[b] != "but":
            b -= 1
            continue
        e = next((j for j in range(b + 1, len(out)) if out[j] in _DENIAL_STOPS), len(out))
        tail = out[b + 1 : e]
        start = max((j for j in range(b) if out[j] == "."), default=-1) + 1
        r = max((j for j in range(start, b) if out[j] in place_starts), default=None)
        if tail and "not" in tail and set(tail) <= DENIAL_WORDS and r is not None:
            del out[b:e]
            out.insert(r, "not")
        b -= 1
    return out
