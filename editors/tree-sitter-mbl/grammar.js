/**
 * Tree-sitter grammar of MBL, the MinDART behavior language.
 *
 * It follows lang/src/syntax/mbl.pest (the normative grammar) production for production;
 * editors/test.sh parses every example and test program with it and fails on any ERROR or
 * MISSING node, so the two cannot drift apart silently.
 */

const PREC = {
  or: 1,
  and: 2,
  cmp: 3,
  add: 4,
  mul: 5,
  unary: 6,
  postfix: 7,
};

const commaSep1 = (rule) => seq(rule, repeat(seq(',', rule)));

module.exports = grammar({
  name: 'mbl',

  extras: ($) => [/\s/, $.comment],

  word: ($) => $.identifier,

  conflicts: ($) => [],

  rules: {
    source_file: ($) => repeat(choice($.import, $.platform, $.program)),

    comment: (_) =>
      token(choice(seq('//', /[^\n]*/), seq('/*', /[^*]*\*+([^/*][^*]*\*+)*/, '/'))),

    identifier: (_) => /[A-Za-z_][A-Za-z0-9_]*/,
    number: (_) => token(seq(/[0-9]+/, optional(/\.[0-9]+/), optional(/[A-Za-z_][A-Za-z0-9_]*/))),
    color: (_) => token(seq('#', /[A-Za-z_][A-Za-z0-9_]*/)),
    string: (_) => /"[^"\n]*"/,

    import: ($) => seq('import', $.string),

    platform: ($) =>
      seq('platform', field('name', $.identifier), '{', repeat($._platform_member), '}'),
    _platform_member: ($) => choice($.sensor, $.actuator, $.device, $.param, $.op),

    program: ($) =>
      seq(
        'program',
        field('name', $.identifier),
        'on',
        field('platform', $.identifier),
        '{',
        repeat($._program_member),
        '}',
      ),
    _program_member: ($) => choice($.param, $.var, $.resource, $.state),

    sensor: ($) => seq('sensor', field('name', $.identifier), ':', $._type),
    actuator: ($) => seq('actuator', field('name', $.identifier), $.formals),
    device: ($) =>
      seq('device', field('name', $.identifier), optional('stateful'), optional(seq('restore', $._expr))),
    param: ($) => seq('param', field('name', $.identifier), ':', $._type, '=', $._expr),
    op: ($) =>
      seq(
        'op',
        field('name', $.identifier),
        $.formals,
        optional(seq('->', $._type)),
        optional(seq('uses', $.ident_list)),
        optional(seq('takes', $._expr)),
        optional('atomic'),
      ),
    formals: ($) => seq('(', optional(seq(commaSep1($.formal), optional(','))), ')'),
    formal: ($) => seq(field('name', $.identifier), ':', $._type),
    ident_list: ($) => commaSep1($.identifier),

    var: ($) => seq('var', field('name', $.identifier), ':', $._type, optional(seq('=', $._expr))),
    resource: ($) => seq('resource', field('device', $.identifier), ':', $.protocol),
    protocol: (_) => choice('none', 'inherit', 'ceiling'),

    state: ($) =>
      seq(optional('initial'), 'state', field('name', $.identifier), '{', repeat($.behavior), '}'),

    behavior: ($) =>
      seq(
        'behavior',
        field('name', $.identifier),
        'priority',
        field('priority', $.number),
        repeat(choice($.trigger, $.deadline, $.preserves)),
        $.block,
      ),
    trigger: ($) =>
      choice(
        seq('when', $._expr),
        // `every P when C` is one trigger (the PEG takes the `when` greedily).
        prec.right(seq('every', $._expr, optional(seq('when', $._expr)))),
        seq('after', $._expr),
        'always',
      ),
    deadline: ($) => seq('deadline', $._expr),
    preserves: ($) => seq('preserves', $.ident_list),

    _type: ($) => choice($.option_type, $.stack_type, $.type_name),
    option_type: ($) => seq('option', '<', $._type, '>'),
    stack_type: ($) => seq('stack', '<', $._type, ',', $.number, '>'),
    type_name: ($) => $.identifier,

    block: ($) => seq('{', repeat($._stmt), '}'),
    _stmt: ($) =>
      choice(
        $.let_stmt,
        $.if_let,
        $.if_stmt,
        $.loop_stmt,
        $.repeat_stmt,
        $.lock_stmt,
        $.goto_stmt,
        $.wait_until,
        $.wait_stmt,
        $.assign,
        $.expr_stmt,
      ),
    let_stmt: ($) =>
      seq('let', field('name', $.identifier), optional(seq(':', $._type)), '=', $._expr),
    if_let: ($) =>
      seq('if', 'let', field('name', $.identifier), '=', $._expr, $.block, optional($.else_part)),
    if_stmt: ($) => seq('if', $._expr, $.block, optional($.else_part)),
    else_part: ($) => seq('else', choice($.if_let, $.if_stmt, $.block)),
    loop_stmt: ($) => seq('loop', $.block),
    repeat_stmt: ($) => seq('repeat', $._expr, $.block),
    lock_stmt: ($) => seq('lock', $.ident_list, $.block),
    goto_stmt: ($) => seq('goto', field('state', $.identifier)),
    wait_until: ($) => seq('wait', 'until', $._expr),
    wait_stmt: ($) => seq('wait', $._expr),
    assign: ($) => seq(field('target', $.identifier), '=', $._expr),
    expr_stmt: ($) => prec.right(seq($._expr, optional(seq('for', $._expr)))),

    _expr: ($) =>
      choice(
        $.binary,
        $.unary,
        $.method_call,
        $.field,
        $.number,
        $.color,
        $.boolean,
        $.none,
        $.name,
        $.call,
        $.paren,
        $.tuple,
      ),
    binary: ($) =>
      choice(
        prec.left(PREC.or, seq($._expr, 'or', $._expr)),
        prec.left(PREC.and, seq($._expr, 'and', $._expr)),
        prec.left(PREC.cmp, seq($._expr, choice('==', '!=', '<=', '>=', '<', '>'), $._expr)),
        prec.left(PREC.add, seq($._expr, choice('+', '-'), $._expr)),
        prec.left(PREC.mul, seq($._expr, choice('*', '/'), $._expr)),
      ),
    unary: ($) => prec(PREC.unary, seq(choice('not', '-'), $._expr)),
    method_call: ($) =>
      // `.m(args)` before `.f`, as the PEG tries them: `(` after `.f` is its arguments.
      prec(PREC.postfix + 1, seq($._expr, '.', field('method', $.identifier), $.args)),
    field: ($) => prec(PREC.postfix, seq($._expr, '.', field('field', $.identifier))),
    boolean: (_) => choice('true', 'false'),
    none: (_) => 'none',
    name: ($) => prec(-1, $.identifier),
    call: ($) => prec(PREC.postfix, seq(field('callee', $.identifier), $.args)),
    args: ($) => seq('(', optional(commaSep1($._expr)), ')'),
    paren: ($) => seq('(', $._expr, ')'),
    tuple: ($) => seq('(', $._expr, repeat1(seq(',', $._expr)), ')'),
  },
});
