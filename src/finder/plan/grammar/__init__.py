"""The referring-expression grammar the rule planner reads queries with, and its ranking rules.

The package: ``words`` (the word tables, contractions, sentence marks), ``ranking``
(``cut_ranking``), ``groups`` (``cut_group``, ``cut_partitive``) and ``rewrites`` (the idioms
rewritten first); this module documents the grammar and lists every word it reads
(``GRAMMAR_WORDS``).

``finder.plan.parse`` implements the grammar below over lower-cased word tokens; this module
holds the sentence and ranking rules (superlatives, comparatives, ordinals, partitives).
Grammar (EBNF-ish; ``[x]`` optional, ``{x}`` repeated, ``|`` alternatives)::

    description = sentence { ("." | "?" | "!" | ";") sentence } ;
    sentence    = [ wrapper ] [ partitive "," ] subject [ copula ] { modifier } ;
    wrapper     = "could you find" | "i'm looking for" | "where did i put" | "can you tell me
                   where" | "this is" | "there is" | "i'm thinking of" | ... (dropped; so is a
                   where-question's final verb: "where'd the X go", "... got to", QUESTION_TAILS) ;
    partitive   = ("of" | "among" | "out of") [ "all" ] np ;   (* names the target of "the one" *)
    subject     = np | pronoun ;                        (* "it", "this", "the one", "that" *)
    np          = { det | number | adjective | ranking-word | noun-modifier } head [ "of" np ] ;
    adjective   = colour | size | material | state | "made of" material ;
    head        = known category (longest alias, head-final) | unknown noun (WordNet-resolved) ;
    modifier    = [ "not" ] relation np { ("and" | "or" | ",") np }     (* binary relation *)
                | [ "not" ] "between" np "and" np                        (* ternary: two supports *)
                | "against the wall" | "in the corner"                    (* primary relations *)
                | scope | ranking-phrase ;
    scope       = [ "not" ] room-prep [ det ] [ floor ] room { "or" [ room-prep ] [ det ] room }
                | "outside" [ "of" ] [ det ] room                      (* a negated room *)
                | [ "not" ] floor-phrase { "or" floor-phrase } ;       (* hard rooms, floors *)
    floor-phrase = [ "on" | "at" | "in" ] [ "the" ] ( ordinal { ("or" | "and" | ",") ordinal }
                  ( "floor" | "level" | "storey" ) | ( "floor" | "level" ) number | "upstairs" | ... ) ;
    ranking-phrase =
          superlative [ "away" ] [ "to" | "from" ] np        (* "nearest (to) the door" *)
        | comparative [ "of" [ "the" ] number ]              (* "smaller of the two" *)
        | ordinal [ superlative ] head "from" ( side | np )  (* "second chair from the door" *)
        | ["all the way"] ("on" | "to" | "at") "the" [ "far" | "very" ] side [ "end" ]
                                                             (* "the cup on the left" *)
        | ("farthest" | "furthest" | "most") [ ("to" | "towards" | "on" | "at") [ "the" ] ] side
                                                             (* left/right/front/back: "leftmost" *)
        | det ( side | "top" | "bottom" ) head ;             (* "the left chair", "top shelf" *)
    side        = "left" | "right" | "top" | "bottom" | "front" | "back" ;

Idioms rewritten first: "with the A on one side and the B on the other" is "between the A and
the B"; "not the X <relation> Y but the other one" is "the X not <relation> Y"; "at the
greatest / least distance from Y" is "farthest / nearest from Y"; in a sentence with an ordinal,
"counting (starting, going) from the Y, the second X" and "the second X, counting from the left"
are "the second X from the Y / the left"; a verb of having with a locative aimed back at the
target ("the shelf with three books on it", "which table has two chairs next to it") is the
relation read the other way round ("the shelf holding three books", "the table next to two
chairs"; ``possession``).

Sentences after the first describe the target when their subject is a pronoun ("it", "this",
"the one") or the target's head noun again ("The chair is at the table"): their attributes,
relations and ranking merge onto the target. A sentence whose subject is another object and
whose relation names the target by pronoun ("A lamp is on it") adds that object as a support
with the inverse relation (holds for on / in it); other sentences about other objects are noted
and skipped.

Reference frame: left/right, in front of/behind, leftmost/rightmost and from the left/right are
the *viewer's*, i.e. the camera of the recording's frames that show the objects (lateral grows
to the viewer's right, depth away from the viewer), as ScanRefer/Nr3D annotators describe what
they see. "in front of X" means between the viewer and X.

Ranking readings (``RankingSpec``): nearest/closest/farthest/furthest [to/from] Y -> distance
min/max with reference Y (without a landmark: ``depth`` min/max, distance from the viewer);
largest/biggest/smallest/tiniest -> volume; tallest/shortest -> height; longest -> length;
highest/topmost/top -> top max, lowest/bottom-most/bottom -> bottom min; leftmost/rightmost ->
lateral min/max; frontmost/backmost -> depth min/max. A comparative ("taller", "closer to")
has form "comparative" and ``group`` when a number is said ("of the two" -> 2). An ordinal
("second ... from the door", "third from the left", "second largest") has form "ordinal" and
``index``; "from the right/top/back" reverses the order of the left/bottom/front reading.

Group readings (``cut_group``, tables under "groups" below; definitions in
``finder.evidence.groups``): lone / solitary / isolated X, "X on its own / by itself / apart from
the others" -> isolation max; the middle / centre X (of the row / of the three), "X in the middle
(of the row)", "X between the other two" -> centrality min; "one of the twin / two Xs", "either
of the two Xs", "one of the pair of Xs" -> a pair (``GroupSpec``); "one / any of the three Xs" ->
a group of three; "whichever of the four Xs" (or a stated size beside a superlative) -> a size
hint; "the only X" -> the one that fits. Beside a comparative a stated size is the comparative's
("the one of the two vases that is nearer the clock").
"""

from __future__ import annotations

from finder.plan.grammar.apposition import coloured, copula_apposition, pronoun_verb, speaker_clause
from finder.plan.grammar.comparisons import denied_object, place_after_choice, than_choice, which_verb
from finder.plan.grammar.groups import (
    ARRANGEMENTS,
    COMPLEMENT_PREPS,
    GROUP_ADJECTIVES,
    GROUP_NOUNS,
    GROUP_PHRASES,
    MEMBER_LEADS,
    ONLY_WORDS,
    OTHERS_HEADS,
    PAIR_NOUNS,
    PAIR_WORDS,
    GroupMatch,
    cut_group,
    cut_partitive,
    drop_arrangement,
)
from finder.plan.grammar.ranking import COUNTING_VERBS, SIDE_SUPERLATIVE, counting_from, cut_ranking, less_than
from finder.plan.grammar.relatives import pied_piped
from finder.plan.grammar.rewrites import (
    _PARTICIPLES,
    ADDRESSED,
    COMMAND_VERBS,
    DISTANCE_WORDS,
    FACING_AWAY,
    GOAL_PARTICIPLES,
    HAVING,
    INTRODUCERS,
    NOT_GOALS,
    QUESTION_TAILS,
    STANCE_CONJUNCTIONS,
    STANCE_PARTICIPLES,
    STANCE_SUBJECTS,
    VIEWPOINT_OPENERS,
    compared_with,
    drop_introducer,
    drop_question_tail,
    either_side,
    errand,
    facing_away,
    far_side,
    goal_place,
    keyword_places,
    laid_over,
    leaning,
    named_for,
    not_but_other,
    opposite_from,
    other_side_of,
    past_places,
    possession,
    side_of_group,
    side_one,
    softened,
    viewpoint,
    vocative,
    where_is,
    within_distance,
)
from finder.plan.grammar.words import (
    COMPARATIVES,
    DISTANCE_PREPS,
    NUMBERS,
    ORDINALS,
    RANK_STARTS,
    SIDE_WORDS,
    SIDES,
    SPLICE_SUBJECTS,
    SPLICE_VERBS,
    SUPERLATIVES,
    TWO_WORD,
    Order,
    RankMatch,
    expand_contractions,
    split_sentences,
)

__all__ = [
    "pied_piped",
    "ADDRESSED",
    "ARRANGEMENTS",
    "COMMAND_VERBS",
    "COMPARATIVES",
    "COMPLEMENT_PREPS",
    "COUNTING_VERBS",
    "DISTANCE_PREPS",
    "DISTANCE_WORDS",
    "FACING_AWAY",
    "GOAL_PARTICIPLES",
    "GRAMMAR_WORDS",
    "GROUP_ADJECTIVES",
    "GROUP_NOUNS",
    "GROUP_PHRASES",
    "GroupMatch",
    "HAVING",
    "INTRODUCERS",
    "MEMBER_LEADS",
    "NOT_GOALS",
    "NUMBERS",
    "ONLY_WORDS",
    "ORDINALS",
    "OTHERS_HEADS",
    "Order",
    "PAIR_NOUNS",
    "PAIR_WORDS",
    "QUESTION_TAILS",
    "RANK_STARTS",
    "RankMatch",
    "SIDES",
    "SIDE_SUPERLATIVE",
    "SIDE_WORDS",
    "SPLICE_SUBJECTS",
    "SPLICE_VERBS",
    "STANCE_CONJUNCTIONS",
    "STANCE_PARTICIPLES",
    "STANCE_SUBJECTS",
    "SUPERLATIVES",
    "TWO_WORD",
    "VIEWPOINT_OPENERS",
    "counting_from",
    "cut_group",
    "cut_partitive",
    "cut_ranking",
    "drop_arrangement",
    "drop_introducer",
    "drop_question_tail",
    "either_side",
    "errand",
    "expand_contractions",
    "facing_away",
    "far_side",
    "goal_place",
    "keyword_places",
    "compared_with",
    "place_after_choice",
    "than_choice",
    "which_verb",
    "denied_object",
    "copula_apposition",
    "coloured",
    "speaker_clause",
    "pronoun_verb",
    "laid_over",
    "leaning",
    "softened",
    "side_of_group",
    "less_than",
    "named_for",
    "not_but_other",
    "opposite_from",
    "other_side_of",
    "past_places",
    "possession",
    "side_one",
    "split_sentences",
    "viewpoint",
    "vocative",
    "where_is",
    "within_distance",
]


# every word the grammar's rules read (the query reader's pre-pass never "corrects" them)
GRAMMAR_WORDS: frozenset[str] = frozenset(
    w
    for phrase in [
        *SUPERLATIVES,
        *COMPARATIVES,
        *SIDE_WORDS,
        *ORDINALS,
        *NUMBERS,
        *SIDES,
        *DISTANCE_PREPS,
        *COMMAND_VERBS,
        *HAVING,
        *_PARTICIPLES,
        *(" ".join(k) for k in TWO_WORD),
        *(" ".join(k) for k in INTRODUCERS),
        *(" ".join(k) for k in VIEWPOINT_OPENERS),
        *(" ".join(k) for k in QUESTION_TAILS),
        *COUNTING_VERBS,
        # the group words that open a reading (not the nouns and phrases after them: "rank", "lot"
        # would become words a typo is corrected to, "rak" -> "rank" instead of "rack")
        *GROUP_ADJECTIVES,
        *(" ".join(k) for k in MEMBER_LEADS),
        *PAIR_WORDS,
        *ONLY_WORDS,
    ]
    for w in phrase.split()
)
