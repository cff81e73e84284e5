; Highlights for MBL (Helix, Neovim, Zed).

(comment) @comment
(string) @string
(number) @number
(color) @constant
(boolean) @constant.builtin.boolean
(none) @constant.builtin
(protocol) @constant.builtin

[
  "import" "platform" "program" "on" "sensor" "actuator" "device" "param" "op"
  "var" "resource" "state" "behavior"
] @keyword

[
  "stateful" "restore" "uses" "takes" "atomic" "initial" "priority" "when"
  "every" "always" "deadline" "preserves"
] @keyword.storage.modifier

[ "let" ] @keyword
[ "if" "else" ] @keyword.control.conditional
[ "loop" "repeat" ] @keyword.control.repeat
[ "lock" "goto" "wait" "until" "for" ] @keyword.control
[ "not" "and" "or" ] @keyword.operator
[ "option" "stack" ] @type.builtin

[ "==" "!=" "<=" ">=" "<" ">" "+" "-" "*" "/" "=" "->" ] @operator
[ "(" ")" "{" "}" ] @punctuation.bracket
[ "," ":" "." ] @punctuation.delimiter

(type_name) @type
(program name: (identifier) @namespace)
(program platform: (identifier) @type)
(platform name: (identifier) @type)
(state name: (identifier) @type)
(goto_stmt state: (identifier) @type)
(behavior name: (identifier) @function)
(op name: (identifier) @function)
(actuator name: (identifier) @function.method)
(sensor name: (identifier) @variable.other.member)
(device name: (identifier) @variable.other.member)
(param name: (identifier) @constant)
(var name: (identifier) @variable)
(formal name: (identifier) @variable.parameter)
(call callee: (identifier) @function)
(method_call method: (identifier) @function.method)
(field field: (identifier) @variable.other.member)
(name (identifier) @variable)
